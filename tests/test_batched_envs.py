"""Batched classic-control envs must be indistinguishable from gymnasium's own.

Every comparison here is exact (``assert_array_equal``): observations, float64
physics states, rewards, done flags and episode lengths are bit-identical to
the single envs, so no tolerance is needed anywhere.
"""

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
import pytest

from rein2_tiers.inner.batch import (
    NATIVE_BATCHES,
    AcrobotEpisodeBatch,
    CartPoleEpisodeBatch,
    CartPoleFamilyEpisodeBatch,
    EpisodeBatch,
    GymEpisodeBatch,
    MountainCarEpisodeBatch,
    NativeEpisodeBatch,
    has_native_batch,
    make_episode_batch,
)

SEEDS = [0, 1, 7, 42, 1234, 2**31 - 1]
MAX_STEPS = 1000  # longer than any episode below; bounds the action tables

Policy = Callable[[np.ndarray, int, npt.NDArray[np.int64]], np.ndarray]
"""(observations of some episodes, time step, their episode indices) -> their actions."""

# Hand-made controllers that end episodes at different times, so termination,
# compaction of the active set and truncation are all exercised.
HEURISTICS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "CartPole-v1": lambda obs: (obs[:, 2] + 0.5 * obs[:, 3] > 0).astype(np.int64),
    "CartPoleFamily-v0": lambda obs: (obs[:, 2] + 0.5 * obs[:, 3] > 0).astype(np.int64),
    "Acrobot-v1": lambda obs: np.where(obs[:, 4] + obs[:, 5] > 0, 2, 0),
    "MountainCar-v0": lambda obs: np.where(obs[:, 1] >= 0, 2, 0),
}


def make_policy(env_id: str, num_envs: int, explore: float | None) -> Policy:
    """A fixed random action table, or a heuristic that takes its action with prob. ``explore``."""
    rng = np.random.default_rng(2024)
    space = gym.make(env_id).action_space
    if isinstance(space, gym.spaces.Box):
        table = rng.uniform(space.low, space.high, size=(MAX_STEPS, num_envs, *space.shape))
        table = table.astype(space.dtype)
    else:
        table = rng.integers(0, space.n, size=(MAX_STEPS, num_envs))
    if explore is None:
        return lambda obs, t, idx: table[t, idx]
    coin = rng.random((MAX_STEPS, num_envs))
    heuristic = HEURISTICS[env_id]
    return lambda obs, t, idx: np.where(coin[t, idx] < explore, table[t, idx], heuristic(obs))


def assert_bitwise_equal(got: npt.ArrayLike, want: npt.ArrayLike) -> None:
    """Same dtype and bytes; ``assert_array_equal`` alone would accept -0.0 for 0.0."""
    got, want = np.asarray(got), np.asarray(want)
    np.testing.assert_array_equal(got, want)  # for a readable diff
    assert got.dtype == want.dtype and got.tobytes() == want.tobytes()


@dataclass
class Trajectory:
    """What one episode showed: obs before each step, rewards and done flags of each step."""

    observations: list[np.ndarray] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    dones: list[bool] = field(default_factory=list)


def single_env_trajectory(
    env_id: str, kwargs: dict[str, Any], seed: int, i: int, policy: Policy
) -> Trajectory:
    """Episode i on a plain ``gymnasium.make`` env, the ground truth."""
    env = gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=seed)
    traj = Trajectory()
    for t in range(MAX_STEPS):
        traj.observations.append(obs)
        traj.states.append(np.asarray(getattr(env.unwrapped, "state", ()), dtype=np.float64))
        action = policy(obs[None], t, np.array([i]))[0]
        obs, reward, terminated, truncated, _ = env.step(action.item() if action.ndim == 0 else action)
        traj.rewards.append(reward)
        traj.dones.append(terminated or truncated)
        if terminated or truncated:
            return traj
    raise AssertionError("episode did not end")


def batch_trajectories(batch: EpisodeBatch, seeds: list[int], policy: Policy) -> list[Trajectory]:
    """All episodes through the batch, the way an evaluator drives it."""
    trajs = [Trajectory() for _ in seeds]
    obs = batch.reset(seeds)
    assert obs.dtype == np.float32 and obs.shape[0] == len(seeds)
    np.testing.assert_array_equal(batch.active, np.arange(len(seeds)))
    for t in range(MAX_STEPS):
        idx = batch.active.copy()
        for k, i in enumerate(idx):
            trajs[i].observations.append(obs[k])
            if isinstance(batch, NativeEpisodeBatch):
                trajs[i].states.append(batch.state[:, k].astype(np.float64))
        obs, rewards, done = batch.step(policy(obs, t, idx))
        assert obs.dtype == np.float32 and rewards.dtype == np.float64 and done.dtype == np.bool_
        assert rewards.shape == done.shape == idx.shape
        np.testing.assert_array_equal(batch.active, idx[~done])
        assert obs.shape[0] == batch.active.size
        for i, reward, d in zip(idx, rewards, done, strict=True):
            trajs[i].rewards.append(reward)
            trajs[i].dones.append(d)
        if not batch.active.size:
            return trajs
    raise AssertionError("batch did not finish")


def assert_same_episodes(
    env_id: str, kwargs: dict[str, Any], batch: EpisodeBatch, policy: Policy, *, compare_states: bool
) -> list[int]:
    """Bit-identical episodes, batch vs. single envs; returns the episode lengths."""
    got = batch_trajectories(batch, SEEDS[: batch.num_envs], policy)
    lengths = []
    for i, seed in enumerate(SEEDS[: batch.num_envs]):
        want = single_env_trajectory(env_id, kwargs, seed, i, policy)
        assert len(got[i].rewards) == len(want.rewards), f"episode {i} length"
        # The batch returns no observation after an episode's last step.
        assert_bitwise_equal(np.stack(got[i].observations), np.stack(want.observations))
        assert_bitwise_equal(np.array(got[i].rewards, np.float64), np.array(want.rewards, np.float64))
        assert_bitwise_equal(got[i].dones, want.dones)
        if compare_states:
            assert_bitwise_equal(np.stack(got[i].states), np.stack(want.states))
        lengths.append(len(want.rewards))
    return lengths


NATIVE_CASES = [
    ("CartPole-v1", {}, None),
    ("CartPole-v1", {}, 0.1),  # runs to truncation at 500
    ("CartPole-v1", {}, 0.3),
    ("CartPole-v1", {"sutton_barto_reward": True, "max_episode_steps": 150}, 0.4),  # -1 or 0 at the end
    # The physics family: each constant changed (ints too, as YAML gives them), alone and together.
    ("CartPoleFamily-v0", {}, 0.3),
    ("CartPoleFamily-v0", {"length": 0.75}, None),
    ("CartPoleFamily-v0", {"length": 0.3, "force_mag": 14.0}, 0.1),  # runs to truncation at 500
    ("CartPoleFamily-v0", {"masspole": 0.3, "masscart": 0.7, "gravity": 12}, 0.3),
    ("CartPoleFamily-v0", {"length": 0.8, "masspole": 0.2, "gravity": 12.0, "force_mag": 8.0}, 0.2),
    ("CartPoleFamily-v0", {"force_mag": 7, "sutton_barto_reward": True, "max_episode_steps": 150}, 0.4),
    ("Acrobot-v1", {}, None),  # 500 steps of chaotic rk4: the hardest bit-identity check
    ("Acrobot-v1", {}, 0.0),
    ("Acrobot-v1", {"max_episode_steps": 90}, 0.0),
    ("MountainCar-v0", {}, None),  # truncation at 200
    ("MountainCar-v0", {}, 0.3),
    ("MountainCar-v0", {"goal_velocity": 0.01, "max_episode_steps": -1}, 0.1),
    ("MountainCar-v0", {"goal_velocity": 1.0}, 0.0),  # unreachable goal: hits the speed and position clips
]


@pytest.mark.parametrize(("env_id", "kwargs", "explore"), NATIVE_CASES)
def test_native_batch_matches_single_envs(env_id: str, kwargs: dict[str, Any], explore: float | None) -> None:
    batch = make_episode_batch(env_id, kwargs, len(SEEDS))
    assert isinstance(batch, NATIVE_BATCHES[env_id])
    reference = gym.make(env_id, **kwargs)
    assert batch.observation_space == reference.observation_space
    assert batch.action_space == reference.action_space
    lengths = assert_same_episodes(
        env_id, kwargs, batch, make_policy(env_id, len(SEEDS), explore), compare_states=True
    )
    if explore is not None and explore > 0:
        assert len(set(lengths)) > 1, "case meant to end episodes at different times"


@pytest.mark.parametrize("explore", [None, 0.1, 0.3])
def test_cartpole_family_defaults_are_cartpole_v1(explore: float | None) -> None:
    """The family without kwargs is CartPole-v1 itself, in the batch and in gymnasium."""
    policy = make_policy("CartPole-v1", len(SEEDS), explore)
    assert_same_episodes(
        "CartPole-v1", {}, CartPoleFamilyEpisodeBatch(len(SEEDS)), policy, compare_states=True
    )
    assert_same_episodes(
        "CartPoleFamily-v0", {}, CartPoleEpisodeBatch(len(SEEDS)), policy, compare_states=True
    )


@pytest.mark.parametrize("env_id", ["Pendulum-v1", "CartPole-v1"])
def test_gym_episode_batch_matches_single_envs(env_id: str) -> None:
    batch = GymEpisodeBatch(env_id, {}, 3)
    explore = None if env_id == "Pendulum-v1" else 0.3
    assert_same_episodes(env_id, {}, batch, make_policy(env_id, 3, explore), compare_states=False)
    batch.close()


@pytest.mark.parametrize(
    ("env_id", "kwargs", "expected"),
    [
        ("CartPole-v1", {}, CartPoleEpisodeBatch),
        ("CartPole-v1", {"render_mode": None, "sutton_barto_reward": True}, CartPoleEpisodeBatch),
        ("CartPoleFamily-v0", {}, CartPoleFamilyEpisodeBatch),
        (
            "CartPoleFamily-v0",
            {"length": 0.8, "gravity": 12.0, "render_mode": None},
            CartPoleFamilyEpisodeBatch,
        ),
        ("CartPoleFamily-v0", {"length": 0.8, "render_mode": "rgb_array"}, GymEpisodeBatch),
        ("Acrobot-v1", {"max_episode_steps": 10}, AcrobotEpisodeBatch),
        ("MountainCar-v0", {"goal_velocity": 0.1}, MountainCarEpisodeBatch),
        ("CartPole-v1", {"render_mode": "rgb_array"}, GymEpisodeBatch),
        ("MountainCar-v0", {"disable_env_checker": True}, GymEpisodeBatch),
        ("Pendulum-v1", {}, GymEpisodeBatch),
    ],
)
def test_make_episode_batch_picks_native_or_fallback(
    env_id: str, kwargs: dict[str, Any], expected: type
) -> None:
    batch = make_episode_batch(env_id, kwargs, 2)
    assert type(batch) is expected
    assert isinstance(batch, EpisodeBatch)
    assert has_native_batch(env_id) == (env_id in NATIVE_BATCHES)
    batch.close()


@pytest.mark.parametrize(
    "make", [lambda: CartPoleEpisodeBatch(2), lambda: GymEpisodeBatch("CartPole-v1", {}, 2)]
)
def test_episode_batch_rejects_misuse(make: Callable[[], EpisodeBatch]) -> None:
    batch = make()
    with pytest.raises(RuntimeError):
        batch.step(np.array([0, 1]))
    with pytest.raises(ValueError):
        batch.reset([0])
    batch.reset([0, 1])
    with pytest.raises(ValueError):
        batch.step(np.array([0]))


def test_native_batch_rejects_bad_actions_and_limits() -> None:
    batch = AcrobotEpisodeBatch(2)
    batch.reset([0, 1])
    with pytest.raises(ValueError):
        batch.step(np.array([0, 3]))
    with pytest.raises(TypeError):
        batch.step(np.array([0.0, 1.0]))
    with pytest.raises(ValueError):
        AcrobotEpisodeBatch(2, max_episode_steps=0)
