"""How screening and re-check episodes differ from the env itself; the final score plays the env as it is.

``evaluation.screen_max_steps`` stops them early: a hopeless Acrobot agent's episode runs its full 500
steps, the cut makes it cost the cut instead. ``evaluation.screen_reset_bounds`` starts them from wider
states: the native batches draw a start in ``(low, high)`` exactly as gymnasium's classic-control envs
do for ``reset(options={"low": low, "high": high})``, and the gymnasium fallback passes those options
on. The prepared agent is scored, and the race's referee plays, on whole episodes from the env's own start.
"""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from conftest import ROOT, CountingBackend, tiny_dict

from rein2_tiers.cli import main as rein2
from rein2_tiers.config import parse_config
from rein2_tiers.config.schema import EnvConfig
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import make_backend, screening_env
from rein2_tiers.inner.batch import GymEpisodeBatch, make_episode_batch
from rein2_tiers.run import train

SEEDS = [0, 7, 123, 2**30]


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


@pytest.mark.parametrize(
    ("env_id", "bounds"),
    [("CartPole-v1", (-0.2, 0.2)), ("Acrobot-v1", (-0.3, 0.3)), ("MountainCar-v0", (-0.9, -0.2))],
)
def test_a_wider_start_is_drawn_as_gymnasium_draws_it(env_id: str, bounds: tuple[float, float]) -> None:
    options = {"low": bounds[0], "high": bounds[1]}
    env = gym.make(env_id)
    expected = np.array([env.reset(seed=s, options=options)[0] for s in SEEDS], dtype=np.float32)
    kwargs = {"reset_bounds": list(bounds)}
    native = make_episode_batch(env_id, kwargs, len(SEEDS))
    fallback = GymEpisodeBatch(env_id, kwargs, len(SEEDS))
    np.testing.assert_allclose(native.reset(SEEDS), expected, rtol=1e-6, atol=1e-7)
    np.testing.assert_array_equal(fallback.reset(SEEDS), expected)
    own = make_episode_batch(env_id, {}, len(SEEDS)).reset(SEEDS)
    assert not np.allclose(own, expected)  # the bounds did change the start


def test_the_screening_env_carries_the_bounds_and_refuses_an_env_it_cannot_start() -> None:
    screen = screening_env(EnvConfig(id="CartPole-v1"), None, (-0.2, 0.2))
    assert screen.kwargs == {"reset_bounds": [-0.2, 0.2]}
    assert screening_env(EnvConfig(id="CartPole-v1"), 300, (-0.2, 0.2)).kwargs == {
        "reset_bounds": [-0.2, 0.2],
        "max_episode_steps": 300,
    }
    with pytest.raises(ConfigError, match=r"screen_reset_bounds: Pendulum-v1 has no start drawn"):
        screening_env(EnvConfig(id="Pendulum-v1"), None, (-0.2, 0.2))


@pytest.mark.parametrize("bounds", [[0.2, -0.2], [0.1], [0.0, float("inf")]])
def test_bad_bounds_are_one_line(bounds: list[float]) -> None:
    data = tiny_dict("CartPole-v1")
    data["evaluation"]["screen_reset_bounds"] = bounds
    with pytest.raises(ConfigError, match=r"screen_reset_bounds.*low < high"):
        parse_config(data)


def test_screening_plays_the_wider_start_and_the_final_score_the_envs_own(tmp_path: Path) -> None:
    """Same seeds, same agents: only the screening episodes differ; serial and vector agree on both."""
    data = tiny_dict("CartPole-v1")
    data["evaluation"].update(episodes=2, recheck_episodes=1, final_episodes=5)
    data["train"]["meta_steps"] = 4
    plain = train(
        parse_config(data), out_dir=tmp_path / "plain", backend=CountingBackend(make_backend("vector"))
    )
    data["evaluation"]["screen_reset_bounds"] = [-0.2, 0.2]
    runs = {
        name: train(parse_config(data), out_dir=tmp_path / name, backend=CountingBackend(make_backend(name)))
        for name in ("vector", "serial")
    }
    assert runs["vector"].inner_steps == runs["serial"].inner_steps != plain.inner_steps
    (wide,) = runs["vector"].leaves.values()
    (serial,) = runs["serial"].leaves.values()
    assert wide.mean == serial.mean and wide.episodes == 5


def test_the_leaf_screens_from_the_bounds_and_the_final_score_starts_as_the_env() -> None:
    from rein2_tiers.evaluation.serial import SerialBackend
    from rein2_tiers.loop import _tracker
    from rein2_tiers.wiring import build_system

    data = tiny_dict("CartPole-v1")
    data["evaluation"]["screen_reset_bounds"] = [-0.2, 0.2]
    system = build_system(parse_config(data), SerialBackend())
    (child,) = system.outer_envs["meta"].children
    assert child.env.kwargs == {"reset_bounds": [-0.2, 0.2]}  # every generated agent's screening
    tracker = _tracker(system, child.node)
    assert tracker.env.kwargs == {"reset_bounds": [-0.2, 0.2]}  # the re-checks of a new best
    assert tracker.whole_env.kwargs == {}  # the final score: CartPole's own start


def test_a_config_error_crosses_a_process_boundary_whole() -> None:
    """A race worker's ConfigError must reach the CLI as itself (it is pickled back to the parent)."""
    err = pickle.loads(pickle.dumps(ConfigError("evaluation.episodes", "must be positive")))
    assert isinstance(err, ConfigError) and err.path == "evaluation.episodes"
    assert str(err) == "evaluation.episodes: must be positive"


def test_the_wide_race_config_races_and_a_dotted_name_keeps_its_files(tmp_path: Path) -> None:
    """The bundled config races on CartPole's own start (the referee's), and a contestant named with a
    dot (``w0.2``) writes ``w0.2_seed0.json``, not a file cut at the dot."""
    path = ROOT / "configs" / "cartpole_a2c_dqn_linear_race_wide.yaml"
    assert yaml.safe_load(path.read_text())["evaluation"]["screen_reset_bounds"] == [-0.2, 0.2]
    argv = ["race", "--contestants", f"w0.2=rein2:{path}", "--seeds", "0", "--budget", "3000"]
    assert rein2([*argv, "--every", "500", "--out", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "CartPole-v1" / "w0.2_seed0.json").read_text())
    assert (tmp_path / "CartPole-v1" / "w0.2_seed0.csv").is_file()
    assert result["screen_env_steps"] == result["env_steps_used"] > 0
    # seed 0 confirms its first hand-over: 100 referee episodes on CartPole's own start, a mean >= 475
    assert result["confirmed_env_steps"] is not None and len(result["confirmations"]) == 1
    assert 100 * 475 <= result["confirm_steps"] <= 100 * 500
