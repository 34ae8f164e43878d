"""``evaluation.screen_max_steps``: screening and re-check episodes stop early, the final score does not.

A hopeless Acrobot agent's episode runs its full 500 steps; the cut makes it cost the cut instead,
while the prepared agent is still scored on whole episodes of the real env.
"""

from __future__ import annotations

import pytest
from conftest import CountingBackend, tiny_dict

from rein2_tiers.config import parse_config
from rein2_tiers.config.schema import EnvConfig
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import make_backend, screening_env
from rein2_tiers.run import train


def test_the_cut_never_lengthens_an_episode() -> None:
    assert screening_env(EnvConfig(id="Acrobot-v1"), 120).kwargs == {"max_episode_steps": 120}
    assert screening_env(EnvConfig(id="CartPole-v1"), 2000).kwargs == {"max_episode_steps": 500}
    capped = EnvConfig(id="Acrobot-v1", kwargs={"max_episode_steps": 80})
    assert screening_env(capped, 120).kwargs == {"max_episode_steps": 80}
    assert screening_env(capped, None) is capped


def test_a_bad_cut_is_one_line() -> None:
    data = tiny_dict("Acrobot-v1")
    data["evaluation"]["screen_max_steps"] = 0
    with pytest.raises(ConfigError, match="screen_max_steps"):
        parse_config(data)


def test_screening_stops_at_the_cut_and_the_final_score_plays_whole_episodes(tmp_path) -> None:
    data = tiny_dict("Acrobot-v1")
    data["evaluation"].update(screen_max_steps=40, episodes=2, recheck_episodes=2, final_episodes=3)
    data["train"]["meta_steps"] = 6
    backend = CountingBackend(make_backend("vector"))
    result = train(parse_config(data), out_dir=tmp_path, backend=backend)
    (leaf,) = result.leaves.values()
    # every screening and re-check job: 2 episodes of at most 40 steps; 6 meta-steps, re-checks on top
    assert 0 < result.inner_steps <= 6 * 2 * 40 + 6 * 2 * 40
    assert leaf.env_id == "Acrobot-v1" and leaf.episodes == 3
    assert leaf.mean < -40  # whole 500-step episodes: a cut one could not score below -40
