"""Numpy-batched classic-control episodes that reproduce gymnasium 1.4 single envs.

Evaluating a generated agent means many greedy episodes; stepping them as arrays
instead of one Python env each makes that cheap. The physics of CartPole-v1,
Acrobot-v1 and MountainCar-v0 is written once as pure array functions (a
:class:`Dynamics`) and shared by two front ends:

* :class:`EpisodeBatch` implementations: n seeded episodes run side by side,
  finished ones drop out (no autoreset), started exactly like
  ``gymnasium.make(env_id).reset(seed=seeds[i])``.
* :class:`AcrobotVectorEnv` / :class:`MountainCarVectorEnv`: gymnasium
  ``VectorEnv`` s with the conventions of gymnasium's ``CartPoleVectorEnv``.

The arithmetic copies gymnasium's operation order so trajectories are
bit-identical to the single envs (checked in ``tests/test_batched_envs.py``).
States are kept as ``(state_dim, n)`` arrays, like ``CartPoleVectorEnv.state``.
"""

import math
import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any, ClassVar, Protocol, runtime_checkable

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.envs.classic_control.utils import maybe_parse_reset_bounds
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

Float32Array = npt.NDArray[np.float32]
Float64Array = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]
StateArray = npt.NDArray[np.floating[Any]]
"""``(state_dim, n)``; float32 only for Acrobot right after reset, as in gymnasium."""

StepResult = tuple[Float64Array, Float64Array, BoolArray]
"""New state, reward and terminated flag of every stepped env."""


@dataclass(frozen=True, slots=True)
class Dynamics:
    """One env's physics as pure array functions, so both front ends share it.

    Attributes:
        observation_space: The single-env observation space.
        action_space: The single-env (discrete) action space.
        reset_bounds: Default ``(low, high)`` of the initial-state draw.
        sample_state: ``(rng, n, low, high) -> (state_dim, n)`` initial states,
            drawn from ``rng`` exactly as the single env's ``reset`` draws one.
        step: ``(state, actions) -> (state, reward, terminated)``; never
            mutates its inputs.
        observe: ``state -> (n, obs_dim)`` float32 observations.
    """

    observation_space: spaces.Box
    action_space: spaces.Discrete
    reset_bounds: tuple[float, float]
    sample_state: Callable[[np.random.Generator, int, float, float], StateArray]
    step: Callable[[StateArray, IntArray], StepResult]
    observe: Callable[[StateArray], Float32Array]


def _transposed_float32(state: StateArray) -> Float32Array:
    """Observation that is the state itself, cast like ``np.array(s, float32)``."""
    return state.T.astype(np.float32)


# --- CartPole-v1 (gymnasium/envs/classic_control/cartpole.py, euler integrator) ---

_CP_GRAVITY = 9.8
_CP_MASSCART = 1.0
_CP_MASSPOLE = 0.1
_CP_TOTAL_MASS = _CP_MASSPOLE + _CP_MASSCART
_CP_LENGTH = 0.5
_CP_POLEMASS_LENGTH = _CP_MASSPOLE * _CP_LENGTH
_CP_FORCE_MAG = 10.0
_CP_TAU = 0.02
_CP_THETA_THRESHOLD = 12 * 2 * math.pi / 360
_CP_X_THRESHOLD = 2.4


def cartpole_sample_state(rng: np.random.Generator, n: int, low: float, high: float) -> Float64Array:
    """Draw like ``CartPoleEnv.reset`` (``uniform(size=(4,))``) for each column."""
    return rng.uniform(low=low, high=high, size=(4, n))


def cartpole_step(state: StateArray, actions: IntArray, *, sutton_barto_reward: bool = False) -> StepResult:
    """One euler step of ``CartPoleEnv.step``, keeping its operation order."""
    x, x_dot, theta, theta_dot = state
    force = np.where(actions == 1, _CP_FORCE_MAG, -_CP_FORCE_MAG)
    costheta = np.cos(theta)
    sintheta = np.sin(theta)
    temp = (force + _CP_POLEMASS_LENGTH * np.square(theta_dot) * sintheta) / _CP_TOTAL_MASS
    thetaacc = (_CP_GRAVITY * sintheta - costheta * temp) / (
        _CP_LENGTH * (4.0 / 3.0 - _CP_MASSPOLE * np.square(costheta) / _CP_TOTAL_MASS)
    )
    xacc = temp - _CP_POLEMASS_LENGTH * thetaacc * costheta / _CP_TOTAL_MASS
    new = np.empty_like(state, dtype=np.float64)
    np.add(x, _CP_TAU * x_dot, out=new[0])
    np.add(x_dot, _CP_TAU * xacc, out=new[1])
    np.add(theta, _CP_TAU * theta_dot, out=new[2])
    np.add(theta_dot, _CP_TAU * thetaacc, out=new[3])
    terminated = (
        (new[0] < -_CP_X_THRESHOLD)
        | (new[0] > _CP_X_THRESHOLD)
        | (new[2] < -_CP_THETA_THRESHOLD)
        | (new[2] > _CP_THETA_THRESHOLD)
    )
    if sutton_barto_reward:
        reward = np.where(terminated, -1.0, 0.0)
    else:
        reward = np.ones(terminated.shape)
    return new, reward, terminated


def cartpole_dynamics(*, sutton_barto_reward: bool = False) -> Dynamics:
    """Fresh CartPole-v1 dynamics (new space objects, so their RNGs are not shared)."""
    high = np.array(
        [_CP_X_THRESHOLD * 2, np.inf, _CP_THETA_THRESHOLD * 2, np.inf],
        dtype=np.float32,
    )
    return Dynamics(
        observation_space=spaces.Box(-high, high, dtype=np.float32),
        action_space=spaces.Discrete(2),
        reset_bounds=(-0.05, 0.05),
        sample_state=cartpole_sample_state,
        step=partial(cartpole_step, sutton_barto_reward=sutton_barto_reward),
        observe=_transposed_float32,
    )


# --- Acrobot-v1 (gymnasium/envs/classic_control/acrobot.py: "book" dynamics,
# rk4 over [0, dt], torque noise 0) ---

_AC_DT = 0.2
_AC_L1 = 1.0
_AC_M1 = 1.0
_AC_M2 = 1.0
_AC_LC1 = 0.5
_AC_LC2 = 0.5
_AC_I1 = 1.0
_AC_I2 = 1.0
_AC_G = 9.8
_AC_MAX_VEL_1 = 4 * math.pi
_AC_MAX_VEL_2 = 9 * math.pi


def _libm_square(x: Float64Array) -> Float64Array:
    """``x**2`` as numpy computes it for a float64 *scalar* (libm ``pow``).

    Acrobot's ``_dsdt`` squares numpy scalars; libm ``pow(x, 2)`` differs from
    ``x * x`` (what ``array ** 2`` / ``np.square`` compute) in the last ulp for
    ~0.1% of inputs, which the chaotic dynamics amplifies. ``float_power`` with
    a scalar exponent goes through libm ``pow`` and matches (measured).
    """
    return np.float_power(x, 2)


def acrobot_sample_state(
    rng: np.random.Generator, n: int, low: float, high: float
) -> npt.NDArray[np.float32]:
    """Draw like ``AcrobotEnv.reset``, float32 included (it affects the first obs)."""
    return rng.uniform(low=low, high=high, size=(4, n)).astype(np.float32)


def _acrobot_dsdt(y: Float64Array, a: Float64Array) -> Float64Array:
    """``AcrobotEnv._dsdt`` over columns; each expression copies gymnasium's."""
    m1, m2, l1, lc1, lc2 = _AC_M1, _AC_M2, _AC_L1, _AC_LC1, _AC_LC2
    I1, I2, g, pi = _AC_I1, _AC_I2, _AC_G, math.pi  # gymnasium's names
    theta1, theta2, dtheta1, dtheta2 = y
    cos_theta2 = np.cos(theta2)
    sin_theta2 = np.sin(theta2)
    d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * cos_theta2) + I1 + I2
    d2 = m2 * (lc2**2 + l1 * lc2 * cos_theta2) + I2
    phi2 = m2 * lc2 * g * np.cos(theta1 + theta2 - pi / 2.0)
    phi1 = (
        -m2 * l1 * lc2 * _libm_square(dtheta2) * sin_theta2
        - 2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * sin_theta2
        + (m1 * lc1 + m2 * l1) * g * np.cos(theta1 - pi / 2)
        + phi2
    )
    ddtheta2 = (a + d2 / d1 * phi1 - m2 * l1 * lc2 * _libm_square(dtheta1) * sin_theta2 - phi2) / (
        m2 * lc2**2 + I2 - _libm_square(d2) / d1
    )
    ddtheta1 = -(d2 * ddtheta2 + phi1) / d1
    return np.stack((dtheta1, dtheta2, ddtheta1, ddtheta2))


def _wrap_inplace(x: Float64Array, low: float, high: float) -> None:
    """Acrobot's ``wrap``: repeated +/- (high - low), not ``%``, to keep its rounding."""
    diff = high - low
    while (over := x > high).any():
        np.subtract(x, diff, out=x, where=over)
    while (under := x < low).any():
        np.add(x, diff, out=x, where=under)


def acrobot_step(state: StateArray, actions: IntArray) -> StepResult:
    """``AcrobotEnv.step`` (its ``rk4`` with one interval) over columns."""
    y0 = state.astype(np.float64, copy=False)  # gymnasium's np.append upcasts too
    torque = actions.astype(np.float64) - 1.0  # AVAIL_TORQUE = [-1.0, 0.0, +1]
    dt = _AC_DT
    dt2 = dt / 2.0
    k1 = _acrobot_dsdt(y0, torque)
    k2 = _acrobot_dsdt(y0 + dt2 * k1, torque)
    k3 = _acrobot_dsdt(y0 + dt2 * k2, torque)
    k4 = _acrobot_dsdt(y0 + dt * k3, torque)
    new = y0 + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    _wrap_inplace(new[:2], -math.pi, math.pi)
    # gymnasium's bound() is min(max(x, m), M): the same as clip for non-NaN x.
    np.clip(new[2], -_AC_MAX_VEL_1, _AC_MAX_VEL_1, out=new[2])
    np.clip(new[3], -_AC_MAX_VEL_2, _AC_MAX_VEL_2, out=new[3])
    terminated = -np.cos(new[0]) - np.cos(new[1] + new[0]) > 1.0
    return new, np.where(terminated, 0.0, -1.0), terminated


def acrobot_observe(state: StateArray) -> Float32Array:
    """``AcrobotEnv._get_ob``; trig runs in the state's dtype, as gymnasium's does."""
    obs = np.empty((state.shape[1], 6), dtype=np.float32)
    np.cos(state[0], out=obs[:, 0])
    np.sin(state[0], out=obs[:, 1])
    np.cos(state[1], out=obs[:, 2])
    np.sin(state[1], out=obs[:, 3])
    obs[:, 4] = state[2]
    obs[:, 5] = state[3]
    return obs


def acrobot_dynamics() -> Dynamics:
    """Fresh Acrobot-v1 dynamics (new space objects, so their RNGs are not shared)."""
    high = np.array([1.0, 1.0, 1.0, 1.0, _AC_MAX_VEL_1, _AC_MAX_VEL_2], dtype=np.float32)
    return Dynamics(
        observation_space=spaces.Box(low=-high, high=high, dtype=np.float32),
        action_space=spaces.Discrete(3),
        reset_bounds=(-0.1, 0.1),
        sample_state=acrobot_sample_state,
        step=acrobot_step,
        observe=acrobot_observe,
    )


# --- MountainCar-v0 (gymnasium/envs/classic_control/mountain_car.py) ---

_MC_MIN_POSITION = -1.2
_MC_MAX_POSITION = 0.6
_MC_MAX_SPEED = 0.07
_MC_GOAL_POSITION = 0.5
_MC_FORCE = 0.001
_MC_GRAVITY = 0.0025


def mountain_car_sample_state(rng: np.random.Generator, n: int, low: float, high: float) -> Float64Array:
    """Draw like ``MountainCarEnv.reset``: uniform position, zero velocity."""
    return np.stack((rng.uniform(low=low, high=high, size=n), np.zeros(n)))


def mountain_car_step(state: StateArray, actions: IntArray, *, goal_velocity: float = 0) -> StepResult:
    """``MountainCarEnv.step``: clip velocity, then position, then stop at the wall."""
    position, velocity = state
    velocity = velocity + ((actions - 1) * _MC_FORCE + np.cos(3 * position) * (-_MC_GRAVITY))
    new = np.empty_like(state, dtype=np.float64)
    np.clip(velocity, -_MC_MAX_SPEED, _MC_MAX_SPEED, out=new[1])
    np.clip(position + new[1], _MC_MIN_POSITION, _MC_MAX_POSITION, out=new[0])
    new[1, (new[0] == _MC_MIN_POSITION) & (new[1] < 0)] = 0.0
    terminated = (new[0] >= _MC_GOAL_POSITION) & (new[1] >= goal_velocity)
    return new, np.full(terminated.shape, -1.0), terminated


def mountain_car_dynamics(*, goal_velocity: float = 0) -> Dynamics:
    """Fresh MountainCar-v0 dynamics (new space objects, so their RNGs are not shared)."""
    low = np.array([_MC_MIN_POSITION, -_MC_MAX_SPEED], dtype=np.float32)
    high = np.array([_MC_MAX_POSITION, _MC_MAX_SPEED], dtype=np.float32)
    return Dynamics(
        observation_space=spaces.Box(low, high, dtype=np.float32),
        action_space=spaces.Discrete(3),
        reset_bounds=(-0.6, -0.4),
        sample_state=mountain_car_sample_state,
        step=partial(mountain_car_step, goal_velocity=goal_velocity),
        observe=_transposed_float32,
    )


# --- EpisodeBatch ---


@runtime_checkable
class EpisodeBatch(Protocol):
    """n seeded episodes stepped together; finished ones drop out (no autoreset).

    Attributes:
        num_envs: n, fixed at construction.
        active: Ascending int64 indices (into ``0..n-1``) of running episodes.
        observation_space: The single-env observation space.
        action_space: The single-env action space.
    """

    num_envs: int
    active: IntArray

    # Read-only, so implementations may narrow them (e.g. to ``spaces.Discrete``).
    @property
    def observation_space(self) -> gym.Space[Any]: ...

    @property
    def action_space(self) -> gym.Space[Any]: ...

    def reset(self, seeds: Sequence[int]) -> Float32Array:
        """Start episode i like ``env.reset(seed=seeds[i])``; returns ``(n, obs_dim)``."""
        ...

    def step(self, actions: npt.ArrayLike) -> tuple[Float32Array, Float64Array, BoolArray]:
        """Step every active episode, with actions in ``active`` order.

        Returns:
            Observations of the episodes still active afterwards (new ``active``
            order), and the rewards and done (terminated or truncated) flags of
            all episodes that were stepped (old ``active`` order).
        """
        ...

    def close(self) -> None:
        """Release the episodes' resources."""
        ...


def _check_num_envs(num_envs: int) -> int:
    """Reject empty or non-integer batch sizes early, not at the first reset."""
    num_envs = operator.index(num_envs)
    if num_envs < 1:
        raise ValueError(f"num_envs must be positive, got {num_envs}")
    return num_envs


def _check_seeds(seeds: Sequence[int], num_envs: int) -> list[int]:
    """Plain ints, because gymnasium's seeding rejects numpy integers."""
    if len(seeds) != num_envs:
        raise ValueError(f"expected {num_envs} seeds, got {len(seeds)}")
    return [operator.index(seed) for seed in seeds]


def _check_can_step(active: IntArray, actions: np.ndarray) -> None:
    """Fail loudly rather than silently misalign actions with episodes."""
    if active.size == 0:
        raise RuntimeError("no active episodes: call reset() first")
    if actions.ndim == 0 or len(actions) != active.size:
        raise ValueError(f"expected {active.size} actions (one per active episode), got {actions.shape}")


def _resolve_max_episode_steps(env_id: str, max_episode_steps: int | None) -> int | None:
    """The episode limit ``gymnasium.make`` would apply (``None`` = unlimited)."""
    if max_episode_steps is None:
        return gym.spec(env_id).max_episode_steps
    if max_episode_steps == -1:
        return None
    if not isinstance(max_episode_steps, int) or max_episode_steps <= 0:
        raise ValueError(f"max_episode_steps must be a positive int or -1, got {max_episode_steps!r}")
    return max_episode_steps


class NativeEpisodeBatch:
    """:class:`EpisodeBatch` over a :class:`Dynamics`, with state compacted to the active set.

    All episodes start together, so one step counter serves for truncation.

    Attributes:
        state: ``(state_dim, len(active))`` physics state of the active episodes
            (the single env's ``unwrapped.state``, column per episode).
    """

    supported_kwargs: ClassVar[frozenset[str]] = frozenset({"max_episode_steps"})

    def __init__(self, dynamics: Dynamics, env_id: str, num_envs: int, max_episode_steps: int | None) -> None:
        self.num_envs = _check_num_envs(num_envs)
        self.active: IntArray = np.empty(0, dtype=np.int64)
        self.observation_space = dynamics.observation_space
        self.action_space = dynamics.action_space
        self._dynamics = dynamics
        self._max_episode_steps = _resolve_max_episode_steps(env_id, max_episode_steps)
        self.state: StateArray = np.empty((0, 0))
        self._elapsed_steps = 0

    def reset(self, seeds: Sequence[int]) -> Float32Array:
        """Each episode gets its own generator, as a single env seeded with its seed."""
        low, high = self._dynamics.reset_bounds
        self.state = np.concatenate(
            [
                self._dynamics.sample_state(seeding.np_random(seed)[0], 1, low, high)
                for seed in _check_seeds(seeds, self.num_envs)
            ],
            axis=1,
        )
        self._elapsed_steps = 0
        self.active = np.arange(self.num_envs, dtype=np.int64)
        return self._dynamics.observe(self.state)

    def step(self, actions: npt.ArrayLike) -> tuple[Float32Array, Float64Array, BoolArray]:
        """Advance the active episodes and drop those that ended."""
        actions = self._checked_actions(actions)
        state, reward, done = self._dynamics.step(self.state, actions)
        self._elapsed_steps += 1
        if self._max_episode_steps is not None and self._elapsed_steps >= self._max_episode_steps:
            done = np.ones_like(done)
        if done.any():
            keep = ~done
            state = state[:, keep]
            self.active = self.active[keep]
        self.state = state
        return self._dynamics.observe(state), reward, done

    def close(self) -> None:
        """Nothing to release; present for the :class:`EpisodeBatch` protocol."""

    def _checked_actions(self, actions: npt.ArrayLike) -> IntArray:
        """Integer actions in the discrete space, as the single envs require."""
        actions = np.asarray(actions)
        _check_can_step(self.active, actions)
        if actions.ndim != 1 or not np.issubdtype(actions.dtype, np.integer):
            raise TypeError(f"expected a 1-D integer action array, got {actions.dtype} {actions.shape}")
        if actions.min() < 0 or actions.max() >= self.action_space.n:
            raise ValueError(f"actions must lie in {self.action_space}")
        return actions


class CartPoleEpisodeBatch(NativeEpisodeBatch):
    """Batched ``CartPole-v1`` episodes."""

    supported_kwargs = frozenset({"max_episode_steps", "sutton_barto_reward"})

    def __init__(
        self,
        num_envs: int,
        *,
        max_episode_steps: int | None = None,
        sutton_barto_reward: bool = False,
    ) -> None:
        super().__init__(
            cartpole_dynamics(sutton_barto_reward=sutton_barto_reward),
            "CartPole-v1",
            num_envs,
            max_episode_steps,
        )


class AcrobotEpisodeBatch(NativeEpisodeBatch):
    """Batched ``Acrobot-v1`` episodes."""

    def __init__(self, num_envs: int, *, max_episode_steps: int | None = None) -> None:
        super().__init__(acrobot_dynamics(), "Acrobot-v1", num_envs, max_episode_steps)


class MountainCarEpisodeBatch(NativeEpisodeBatch):
    """Batched ``MountainCar-v0`` episodes."""

    supported_kwargs = frozenset({"max_episode_steps", "goal_velocity"})

    def __init__(
        self, num_envs: int, *, max_episode_steps: int | None = None, goal_velocity: float = 0
    ) -> None:
        super().__init__(
            mountain_car_dynamics(goal_velocity=goal_velocity),
            "MountainCar-v0",
            num_envs,
            max_episode_steps,
        )


class GymEpisodeBatch:
    """:class:`EpisodeBatch` over n ``gymnasium.make`` envs, for anything without a native batch.

    Observations are flattened to ``(n, obs_dim)`` float32 so callers see one
    shape contract whichever implementation they get.
    """

    def __init__(self, env_id: str, env_kwargs: dict[str, Any], num_envs: int) -> None:
        self.num_envs = _check_num_envs(num_envs)
        self._envs = [gym.make(env_id, **env_kwargs) for _ in range(self.num_envs)]
        self.active: IntArray = np.empty(0, dtype=np.int64)
        self.observation_space = self._envs[0].observation_space
        self.action_space = self._envs[0].action_space
        self._obs_dim = math.prod(self.observation_space.shape or ())
        self._discrete = isinstance(self.action_space, spaces.Discrete)

    def reset(self, seeds: Sequence[int]) -> Float32Array:
        """Reset env i with ``seeds[i]``."""
        seeds = _check_seeds(seeds, self.num_envs)
        observations = [env.reset(seed=seed)[0] for env, seed in zip(self._envs, seeds, strict=True)]
        self.active = np.arange(self.num_envs, dtype=np.int64)
        return self._stack(observations)

    def step(self, actions: npt.ArrayLike) -> tuple[Float32Array, Float64Array, BoolArray]:
        """Step the active envs one by one and drop those that ended."""
        actions = np.asarray(actions)
        _check_can_step(self.active, actions)
        results = [
            self._envs[i].step(action.item() if self._discrete else action)
            for i, action in zip(self.active, actions, strict=True)
        ]
        rewards = np.array([result[1] for result in results], dtype=np.float64)
        done = np.array([result[2] or result[3] for result in results], dtype=np.bool_)
        self.active = self.active[~done]
        return self._stack([r[0] for r, d in zip(results, done, strict=True) if not d]), rewards, done

    def close(self) -> None:
        """Close every env (renderers, subprocesses, ...)."""
        for env in self._envs:
            env.close()

    def _stack(self, observations: list[Any]) -> Float32Array:
        """``(len, obs_dim)`` float32, also when no episode is left."""
        return np.asarray(observations, dtype=np.float32).reshape(len(observations), self._obs_dim)


class NativeBatchClass(Protocol):
    """A :class:`NativeEpisodeBatch` subclass, built from ``num_envs`` and its ``supported_kwargs``.

    Not ``type[NativeEpisodeBatch]``: the base constructor also takes the dynamics and env id.
    Every subclass accepts ``max_episode_steps``; the other keywords are per env.
    """

    @property
    def supported_kwargs(self) -> frozenset[str]: ...

    def __call__(self, num_envs: int, *, max_episode_steps: int | None = None) -> NativeEpisodeBatch: ...


NATIVE_BATCHES: dict[str, NativeBatchClass] = {
    "CartPole-v1": CartPoleEpisodeBatch,
    "Acrobot-v1": AcrobotEpisodeBatch,
    "MountainCar-v0": MountainCarEpisodeBatch,
}


def has_native_batch(env_id: str) -> bool:
    """Whether ``env_id`` has a numpy implementation (for some kwargs)."""
    return env_id in NATIVE_BATCHES


def make_episode_batch(env_id: str, env_kwargs: dict[str, Any], num_envs: int) -> EpisodeBatch:
    """The native batch when it supports ``env_kwargs``, else :class:`GymEpisodeBatch`.

    ``render_mode=None`` is ignored for the choice since it does not change the
    dynamics; any other render mode needs the real envs.
    """
    native = NATIVE_BATCHES.get(env_id)
    kwargs = {k: v for k, v in env_kwargs.items() if not (k == "render_mode" and v is None)}
    if native is not None and kwargs.keys() <= native.supported_kwargs:
        return native(num_envs, **kwargs)
    return GymEpisodeBatch(env_id, env_kwargs, num_envs)


# --- Gymnasium vector envs ---


class _ClassicControlVectorEnv(VectorEnv[Float32Array, IntArray, np.ndarray]):
    """``VectorEnv`` over a :class:`Dynamics`, following ``CartPoleVectorEnv``.

    Same conventions: one generator (seeded by ``reset``) draws the initial
    states of all envs as one ``(state_dim, num_envs)`` sample and, at
    autoreset, one ``(state_dim, k)`` sample for the k envs that ended on the
    previous step (next-step autoreset, with reward 0 and both flags False);
    ``state`` is public with the same layout. Rewards are float64, like
    ``SyncVectorEnv``.
    """

    # Not a ClassVar (RUF012's advice): gymnasium's ``VectorEnv`` declares ``metadata`` as an instance
    # variable, which mypy will not let a ClassVar override. It stays on the class, as in
    # gymnasium's own envs, so it can be read without an instance.
    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}  # noqa: RUF012

    def __init__(self, dynamics: Dynamics, num_envs: int, max_episode_steps: int) -> None:
        self.num_envs = _check_num_envs(num_envs)
        self.max_episode_steps = max_episode_steps
        self.single_observation_space = dynamics.observation_space
        self.single_action_space = dynamics.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._dynamics = dynamics
        self._low, self._high = dynamics.reset_bounds
        self.state: StateArray | None = None
        self._steps = np.zeros(self.num_envs, dtype=np.int32)
        self._prev_done = np.zeros(self.num_envs, dtype=np.bool_)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Float32Array, dict[str, Any]]:
        """Seed the generator and draw all initial states; ``options`` may set low/high."""
        super().reset(seed=seed)
        self._low, self._high = maybe_parse_reset_bounds(options, *self._dynamics.reset_bounds)
        self.state = self._dynamics.sample_state(self.np_random, self.num_envs, self._low, self._high)
        self._steps = np.zeros(self.num_envs, dtype=np.int32)
        self._prev_done = np.zeros(self.num_envs, dtype=np.bool_)
        return self._dynamics.observe(self.state), {}

    def step(
        self, actions: IntArray
    ) -> tuple[Float32Array, Float64Array, BoolArray, BoolArray, dict[str, Any]]:
        """Step all envs; those done on the previous step are reset instead."""
        assert self.action_space.contains(actions), f"{actions!r} ({type(actions)}) invalid"
        assert self.state is not None, "Call reset before using step method."
        state, reward, terminated = self._dynamics.step(self.state, np.asarray(actions))
        self._steps += 1
        truncated = self._steps >= self.max_episode_steps
        obs = self._dynamics.observe(state)
        if (reset := self._prev_done).any():
            fresh = self._dynamics.sample_state(self.np_random, int(reset.sum()), self._low, self._high)
            state[:, reset] = fresh
            obs[reset] = self._dynamics.observe(fresh)
            self._steps[reset] = 0
            reward[reset] = 0.0
            terminated[reset] = False
            truncated[reset] = False
        self.state = state
        self._prev_done = terminated | truncated
        return obs, reward, terminated, truncated, {}


class AcrobotVectorEnv(_ClassicControlVectorEnv):
    """Vectorised ``Acrobot-v1``, bit-identical to the single env per episode."""

    def __init__(self, num_envs: int = 1, max_episode_steps: int = 500) -> None:
        super().__init__(acrobot_dynamics(), num_envs, max_episode_steps)


class MountainCarVectorEnv(_ClassicControlVectorEnv):
    """Vectorised ``MountainCar-v0``, bit-identical to the single env per episode."""

    def __init__(self, num_envs: int = 1, max_episode_steps: int = 200, goal_velocity: float = 0) -> None:
        super().__init__(mountain_car_dynamics(goal_velocity=goal_velocity), num_envs, max_episode_steps)
