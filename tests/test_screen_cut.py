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
    data["evaluation"].update(screen_max_steps=120, episodes=2, recheck_episodes=2, final_episodes=3)
    data["train"]["meta_steps"] = 6
    backend = CountingBackend(make_backend("vector"))
    result = train(parse_config(data), out_dir=tmp_path, backend=backend)
    (leaf,) = result.leaves.values()
    # every screening and re-check job: 2 episodes of at most 120 steps; 6 meta-steps, re-checks on top
    assert 0 < result.inner_steps <= 6 * 2 * 120 + 6 * 2 * 120
    assert leaf.env_id == "Acrobot-v1" and leaf.episodes == 3
    assert leaf.mean < -120  # whole 500-step episodes: a cut one could not score below -120


def test_a_cut_every_agent_would_pass_is_refused_before_the_run() -> None:
    from rein2_tiers.run import check_config

    data = tiny_dict("Acrobot-v1")
    data["evaluation"]["screen_max_steps"] = 100  # a truncated episode scores -100: Acrobot's threshold
    with pytest.raises(ConfigError, match=r"screen_max_steps: 100 passes every agent.*cut at 101 steps"):
        check_config(parse_config(data))
    data["evaluation"]["screen_max_steps"] = 101
    check_config(parse_config(data))
