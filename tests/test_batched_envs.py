"""Batched classic-control envs must be indistinguishable from gymnasium's own.

Every comparison here is exact (``assert_array_equal``): observations, float64
physics states, rewards, done flags and episode lengths are bit-identical to
the single envs, so no tolerance is needed anywhere.
"""

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
import pytest
from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv
from gymnasium.vector import AutoresetMode, SyncVectorEnv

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
from rein2_tiers.inner.vector_env import AcrobotVectorEnv, MountainCarVectorEnv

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


# --- Vector envs ---

VectorEnvClass = Callable[..., gym.vector.VectorEnv]
VECTOR_ENVS: list[tuple[VectorEnvClass, str]] = [
    (AcrobotVectorEnv, "Acrobot-v1"),
    (MountainCarVectorEnv, "MountainCar-v0"),
]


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
        expected = (
            single.unwrapped._get_ob()
            if env_id == "Acrobot-v1"
            else np.array(single.unwrapped.state, np.float32)
        )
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


SPEED_UP = 5.0
"""The numpy vector envs exist to be fast: at 100 envs they must beat SyncVectorEnv by this much
(measured here: 15-50x; 5x leaves room for a loaded machine)."""


@pytest.mark.slow
@pytest.mark.parametrize(("cls", "env_id"), VECTOR_ENVS)
def test_vector_env_is_faster_than_sync_vector_env(cls: VectorEnvClass, env_id: str) -> None:
    n = 100
    actions = np.random.default_rng(0).integers(0, 3, size=(200, n))

    def seconds_per_step(env: gym.vector.VectorEnv, steps: int) -> float:
        env.reset(seed=0)
        best = np.inf
        for _ in range(3):  # best of three: a busy neighbour only ever makes a round slower
            start = time.perf_counter()
            for a in actions[:steps]:
                env.step(a)
            best = min(best, (time.perf_counter() - start) / steps)
        return best

    ours = seconds_per_step(cls(n), 200)
    sync = seconds_per_step(SyncVectorEnv([lambda: gym.make(env_id)] * n), 20)
    assert sync / ours >= SPEED_UP, f"{cls.__name__} only {sync / ours:.1f}x SyncVectorEnv at {n} envs"
