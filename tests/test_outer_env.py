"""The outer environment: the checkers pass, seeds fix everything, info tells the cost."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from conftest import CONFIGS, tiny_dict
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import rein2_tiers
from rein2_tiers.config import parse_config
from rein2_tiers.errors import EvaluationError
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.wiring import build_system


def _env(**outer):
    data = tiny_dict()
    data["hierarchy"]["nodes"][0]["outer"].update(outer)
    return build_system(parse_config(data)).outer_envs["meta"]


@pytest.mark.parametrize("mode", ["absolute", "offset"])
def test_outer_env_passes_gymnasium_and_sb3_checkers(mode: str) -> None:
    env = _env(action_mode=mode)
    gym_check_env(env, skip_render_check=True)
    sb3_check_env(env)


@pytest.mark.parametrize("observation", ["difference", "zeros", "state"])
def test_every_observation_kind_passes_the_checkers(observation: str) -> None:
    env = _env(observation=observation)
    gym_check_env(env, skip_render_check=True)
    sb3_check_env(env)


def test_zeros_observation_is_one_constant() -> None:
    env = _env(observation="zeros")
    obs, _ = env.reset(seed=0)
    assert env.observation_space.shape == (1,)
    obs, *_ = env.step(env.action_space.sample())
    np.testing.assert_array_equal(obs, [0.0])


def test_state_observation_is_last_action_and_normalised_score() -> None:
    env = _env(observation="state")
    env.reset(seed=0)
    k = env.action_space.shape[0]
    assert env.observation_space.shape == (k + 1,)
    action = np.linspace(-1, 1, k, dtype=np.float32)
    obs, _, _, _, info = env.step(action * 1.5)  # clipped to the action bounds
    np.testing.assert_allclose(obs[:k], np.clip(action * 1.5, -1, 1))
    np.testing.assert_allclose(obs[k], (info["scores"]["inner"] - 22.0) / (475.0 - 22.0), rtol=1e-6)


def test_registered_with_gymnasium() -> None:
    env = gym.make("rein2_tiers:Rein2Outer-v0", config=str(CONFIGS / "tiny_two_tier.yaml"))
    obs, _ = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape
    env.close()


def test_step_semantics() -> None:
    env = _env(horizon=3, action_mode="absolute")
    obs, _ = env.reset(seed=1)
    assert np.all(obs == 0)
    child = env.children[0]
    a1 = np.full(env.action_space.shape, 0.5, np.float32)
    obs1, r1, term, trunc, info = env.step(a1)
    np.testing.assert_allclose(child.current(), 0.5)  # absolute mode, scale 1: weight = action
    np.testing.assert_allclose(obs1, 0.5 - env.children[0].subset.initial)  # s_t = a_t - a_{t-1}
    assert r1 == info["scores"]["inner"] and info["inner_steps"] >= 3 and not term and not trunc
    np.testing.assert_array_equal(info["generated"]["inner"], child.weights)
    obs2, *_ = env.step(-a1)
    np.testing.assert_allclose(obs2, -1.0)
    *_, trunc, _ = env.step(a1)
    assert trunc  # horizon 3


def test_offset_mode_and_scale() -> None:
    env = _env(action_mode="offset", action_scale=0.1)
    env.reset(seed=0)
    before = env.children[0].current().copy()
    env.step(np.ones(env.action_space.shape, np.float32))
    np.testing.assert_allclose(env.children[0].current(), before + 0.1, rtol=1e-6)


def test_action_bound_widens_the_box_and_clips_there() -> None:
    env = _env(action_mode="absolute", action_scale=0.5, action_bound=100.0, observation="state")
    gym_check_env(env, skip_render_check=True)
    assert env.action_space.high.max() == 100.0 and env.action_space.low.min() == -100.0
    env.reset(seed=0)
    k = env.action_space.shape[0]
    action = np.linspace(-150, 150, k, dtype=np.float32)
    obs, *_ = env.step(action)
    np.testing.assert_allclose(env.children[0].current(), 0.5 * np.clip(action, -100, 100), rtol=1e-6)
    np.testing.assert_allclose(obs[:k], np.clip(action, -100, 100))  # inside the observation space
    assert env.observation_space.contains(obs)


def test_unchosen_weights_keep_their_initial_values() -> None:
    env = _env()
    child = env.children[0]
    start = child.weights.copy()
    env.reset(seed=0)
    env.step(env.action_space.sample())
    rest = np.setdiff1d(np.arange(start.size), child.subset.indices)
    np.testing.assert_array_equal(child.weights[rest], start[rest])


def test_nan_action_is_a_clear_error() -> None:
    env = _env()
    env.reset(seed=0)
    with pytest.raises(EvaluationError, match="node 'meta' received a NaN"):
        env.step(np.full(env.action_space.shape, np.nan, np.float32))


def test_same_seed_same_rewards_any_backend() -> None:
    cfg = parse_config(tiny_dict())
    actions = np.random.default_rng(0).uniform(
        -1, 1, (6, build_system(cfg).outer_envs["meta"].action_space.shape[0])
    )

    def rollout(backend=None) -> list[float]:
        env = build_system(cfg, backend).outer_envs["meta"]
        env.reset(seed=7)
        return [env.step(a.astype(np.float32))[1] for a in actions]

    first = rollout()
    assert rollout() == first
    assert rollout(SerialBackend()) == first


def test_public_api_exports() -> None:
    """``__all__`` is the public surface (SB3 style): exactly these names, each the real object."""
    from pettingzoo import AECEnv, ParallelEnv

    from rein2_tiers import envs, evaluation, run, training, transfer, wiring

    assert set(rein2_tiers.__all__) == {
        "AgentFileError", "Backend", "CheckpointError", "ConfigError", "EvalJob", "EvalResult",
        "EvaluationError", "FactoryEnv", "GenerateResult", "MLPSpec", "NodeResult", "OuterEnv", "OuterVecEnv",
        "Rein2Error", "RunConfig", "RunDirError", "RunResult", "SB3Learner", "System", "UnknownNameError",
        "build_graph", "build_system", "env", "evaluate_prepared", "generate", "load_config", "make_backend",
        "parallel_env", "parse_config", "register", "train",
    }  # fmt: skip
    assert rein2_tiers.train is run.train and rein2_tiers.parallel_env is wiring.parallel_env
    assert rein2_tiers.OuterEnv is envs.outer.OuterEnv and rein2_tiers.RunResult is training.export.RunResult
    assert rein2_tiers.make_backend is evaluation.make_backend
    assert rein2_tiers.generate is transfer.generate.generate
    with pytest.raises(AttributeError):
        rein2_tiers.Trainer  # noqa: B018  (gone: train() is the loop)
    config = CONFIGS / "tiny_two_tier.yaml"
    par = rein2_tiers.parallel_env(config)
    assert isinstance(par, ParallelEnv) and par.possible_agents == ["meta"]
    assert par.observation_spaces["meta"] is par.observation_space("meta")
    obs, infos = par.reset(seed=0)
    assert set(infos) == {"meta"} and par.state().shape == obs["meta"].shape
    assert isinstance(rein2_tiers.env(config), AECEnv)


def test_get_state_and_set_state_continue_the_same_episode() -> None:
    """Two envs built alike: copying the state of one into the other makes them step the same."""
    actions = np.random.default_rng(3).uniform(-1, 1, (5, _env().action_space.shape[0])).astype(np.float32)
    first, second = _env(), _env()
    first.reset(seed=1)
    second.reset(seed=99)
    for a in actions[:2]:
        first.step(a)
    second.set_state(first.get_state())
    for a in actions[2:]:
        o1, r1, _, t1, i1 = first.step(a)
        o2, r2, _, t2, i2 = second.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert (r1, t1, i1["scores"]) == (r2, t2, i2["scores"])
