"""The numpy vector envs (Acrobot, MountainCar) behave like gymnasium's: spaces, autoreset, physics.

Their speed against ``SyncVectorEnv`` is a benchmark, not a timed test:
``python benchmarks/eval_throughput.py`` (its report checks >= 10x at 100 envs).
"""

from collections.abc import Callable

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv
from gymnasium.vector import AutoresetMode
from test_batched_envs import MAX_STEPS, assert_bitwise_equal, make_policy

from rein2_tiers.inner.vector_env import AcrobotVectorEnv, MountainCarVectorEnv

VectorEnvClass = Callable[..., gym.vector.VectorEnv]
VECTOR_ENVS: list[tuple[VectorEnvClass, str]] = [
    (AcrobotVectorEnv, "Acrobot-v1"),
    (MountainCarVectorEnv, "MountainCar-v0"),
]


def acrobot_obs(state: np.ndarray) -> np.ndarray:
    """Acrobot-v1's documented observation of a state: cos and sin of both angles, both velocities."""
    return np.array([np.cos(state[0]), np.sin(state[0]), np.cos(state[1]), np.sin(state[1]), *state[2:]])


def in_reset_distribution(env_id: str, obs: np.ndarray) -> bool:
    """Whether observations could come straight from ``reset`` (default bounds)."""
    if env_id == "Acrobot-v1":
        angles = np.arctan2(obs[:, [1, 3]], obs[:, [0, 2]])
        return bool(np.all(np.abs(angles) <= 0.1 + 1e-6) and np.all(np.abs(obs[:, 4:]) <= 0.1))
    return bool(np.all((obs[:, 0] >= -0.6) & (obs[:, 0] <= -0.4) & (obs[:, 1] == 0)))


@pytest.mark.parametrize(("cls", "env_id"), VECTOR_ENVS)
def test_vector_env_conformance(cls: VectorEnvClass, env_id: str) -> None:
    n = 5
    envs = [cls(n), cls(n)]
    single = gym.make(env_id)
    env = envs[0]
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert env.single_observation_space == single.observation_space
    assert env.single_action_space == single.action_space
    assert env.observation_space == gym.vector.utils.batch_space(single.observation_space, n)
    assert env.action_space == gym.vector.utils.batch_space(single.action_space, n)
    resets = [e.reset(seed=3) for e in envs]
    obs, info = resets[0]
    assert isinstance(info, dict)
    assert obs.shape == (n, *single.observation_space.shape) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)
    np.testing.assert_array_equal(obs, resets[1][0])  # seeded reset is deterministic
    env.action_space.seed(0)
    for _ in range(250):  # crosses MountainCar's truncation and autoreset
        actions = env.action_space.sample()
        out, twin = (e.step(actions) for e in envs)
        obs, rewards, terminated, truncated, info = out
        assert env.observation_space.contains(obs)
        assert rewards.shape == terminated.shape == truncated.shape == (n,)
        assert rewards.dtype == np.float64 and terminated.dtype == truncated.dtype == np.bool_
        assert isinstance(info, dict)
        for a, b in zip(out[:4], twin[:4], strict=True):
            np.testing.assert_array_equal(a, b)  # stepping is deterministic
    env.close()


@pytest.mark.parametrize(("cls", "env_id"), VECTOR_ENVS)
def test_vector_env_reset_options_also_bound_autoresets(cls: VectorEnvClass, env_id: str) -> None:
    n = 50
    env = cls(n, max_episode_steps=1)
    low, high = (0.01, 0.02) if env_id == "Acrobot-v1" else (-0.5, -0.49)
    env.reset(seed=0, options={"low": low, "high": high})
    starts = [env.state[0].copy()]  # theta1 or position
    env.step(np.zeros(n, np.int64))  # truncates every episode
    env.step(np.zeros(n, np.int64))  # autoreset step
    starts.append(env.state[0].copy())
    for start in starts:
        assert np.all((start >= low) & (start <= high))


@pytest.mark.parametrize(("cls", "env_id"), VECTOR_ENVS)
def test_vector_env_truncation_autoreset_like_cartpole(cls: VectorEnvClass, env_id: str) -> None:
    n, limit = 4, 5
    ours, theirs = cls(n, max_episode_steps=limit), CartPoleVectorEnv(n, max_episode_steps=limit)
    ours.reset(seed=0)
    theirs.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 2, size=(3 * (limit + 1) + 2, n))
    for t, a in enumerate(actions, start=1):
        obs, r, term, trunc, _ = ours.step(a)
        _, r_cp, term_cp, trunc_cp, _ = theirs.step(a)
        np.testing.assert_array_equal(trunc, trunc_cp)
        np.testing.assert_array_equal(r == 0, r_cp == 0)  # reward 0 exactly on reset steps
        assert not term.any() and not term_cp.any()
        assert trunc.all() == (t % (limit + 1) == limit)  # truncated at 5, 11, 17
        if t % (limit + 1) == 0:  # the step after truncation is the reset step
            assert in_reset_distribution(env_id, obs)
            np.testing.assert_array_equal(r, 0.0)


@pytest.mark.parametrize(("cls", "env_id"), VECTOR_ENVS)
def test_vector_env_autoreset_after_termination(cls: VectorEnvClass, env_id: str) -> None:
    n = 6
    env = cls(n)
    obs, _ = env.reset(seed=1)
    policy = make_policy(env_id, n, explore=0.1)
    prev_done = np.zeros(n, dtype=bool)
    n_terminations = 0
    for t in range(400):
        obs, rewards, terminated, truncated, _ = env.step(policy(obs, t, np.arange(n)))
        assert in_reset_distribution(env_id, obs[prev_done])
        np.testing.assert_array_equal(rewards[prev_done], 0.0)
        assert not (terminated[prev_done] | truncated[prev_done]).any()
        expected = np.where(terminated, 0.0, -1.0) if env_id == "Acrobot-v1" else -1.0
        np.testing.assert_array_equal(rewards[~prev_done], np.broadcast_to(expected, (n,))[~prev_done])
        n_terminations += int(terminated.sum())
        prev_done = terminated | truncated
    assert n_terminations > n  # several envs ended, reset and ended again


@pytest.mark.parametrize(("cls", "env_id"), VECTOR_ENVS)
def test_vector_env_first_episode_matches_single_envs(cls: VectorEnvClass, env_id: str) -> None:
    n = 6
    venv = cls(n)
    vobs, _ = venv.reset(seed=11)
    singles = [gym.make(env_id) for _ in range(n)]
    for i, single in enumerate(singles):
        single.reset(seed=0)
        single.unwrapped.state = venv.state[:, i].copy()  # same start as the vector env's episode i
        expected = acrobot_obs(single.unwrapped.state) if env_id == "Acrobot-v1" else single.unwrapped.state
        expected = np.asarray(expected, np.float32)
        assert_bitwise_equal(vobs[i], expected)
    policy = make_policy(env_id, n, explore=0.3)
    running = np.ones(n, dtype=bool)
    for t in range(MAX_STEPS):
        actions = policy(vobs, t, np.arange(n))
        vobs, vr, vterm, vtrunc, _ = venv.step(actions)
        for i in np.flatnonzero(running):
            obs, r, term, trunc, _ = singles[i].step(actions[i].item())
            assert_bitwise_equal(vobs[i], obs)
            assert_bitwise_equal(venv.state[:, i], np.asarray(singles[i].unwrapped.state, np.float64))
            assert (vr[i], vterm[i], vtrunc[i]) == (r, term, trunc)
            running[i] = not (term or trunc)
        if not running.any():
            return
    raise AssertionError("first episodes did not end")
