"""Numpy classic-control physics that reproduces gymnasium 1.4's single envs.

The physics of CartPole-v1 (with any :class:`CartPoleParams`: the ``CartPoleFamily-v0``
variants), MountainCar-v0 (with any :class:`MountainCarParams` and signs: ``MountainCarFamily-v0``)
and, in :mod:`rein2_tiers.inner.acrobot_physics`, Acrobot-v1 (with any ``AcrobotParams``) is
written once as pure array functions (a :class:`Dynamics`) and shared by two front ends: the
episode batches of :mod:`rein2_tiers.inner.batch` (what evaluation steps) and the gymnasium
``VectorEnv`` s of :mod:`rein2_tiers.inner.vector_env`.

The arithmetic copies gymnasium's operation order so trajectories are bit-identical to the
single envs (checked in ``tests/test_batched_envs.py``). States are kept as ``(state_dim, n)``
arrays, like ``CartPoleVectorEnv.state``.
"""

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np
import numpy.typing as npt
from gymnasium import spaces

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


def _signed_float32(signs: Float32Array, state: StateArray) -> Float32Array:
    """The state as float32 observations, each dimension times its sign (+-1: exact).

    A multiply, not ``np.negative(obs[:, i], out=obs[:, i])``: numpy 2.4.6 computes that in-place
    strided negation wrongly (measured: a (5, 4) float32 column came back shuffled).
    """
    obs = state.T.astype(np.float32)
    obs *= signs
    return obs


def positive_constant(value: object, what: str) -> float:
    """A physical constant as a float: a positive finite number (ints, e.g. from YAML, behave as
    floats, like in gymnasium's arithmetic); one clear error naming ``what`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{what} must be a number, got {value!r}")
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{what} must be positive and finite, got {value!r}")
    return value


# --- CartPole-v1 (gymnasium/envs/classic_control/cartpole.py, euler integrator) ---

_CP_TAU = 0.02
_CP_THETA_THRESHOLD = 12 * 2 * math.pi / 360
_CP_X_THRESHOLD = 2.4


@dataclass(frozen=True, slots=True)
class CartPoleParams:
    """CartPole's physical constants (defaults = CartPole-v1's), so one step serves the whole family.

    ``total_mass`` and ``polemass_length`` are derived, never given, so they cannot drift
    from the masses and length; they are computed as ``CartPoleEnv.__init__`` does (same
    float operations, hence bit-identical trajectories).

    Attributes:
        gravity: Gravitational acceleration (m/s^2).
        masscart: Mass of the cart (kg).
        masspole: Mass of the pole (kg).
        length: Half the pole's length (m), as gymnasium names it.
        force_mag: Magnitude of the push of either action (N).
    """

    gravity: float = 9.8
    masscart: float = 1.0
    masspole: float = 0.1
    length: float = 0.5
    force_mag: float = 10.0

    def __post_init__(self) -> None:
        for name in CARTPOLE_PARAM_NAMES:
            object.__setattr__(self, name, positive_constant(getattr(self, name), f"CartPole {name}"))

    @property
    def total_mass(self) -> float:
        """``masspole + masscart``, in gymnasium's order."""
        return self.masspole + self.masscart

    @property
    def polemass_length(self) -> float:
        """``masspole * length``, in gymnasium's order."""
        return self.masspole * self.length


CARTPOLE_PARAM_NAMES: tuple[str, ...] = ("gravity", "masscart", "masspole", "length", "force_mag")
"""The keyword arguments of the CartPole family (fields of :class:`CartPoleParams`)."""

CARTPOLE_V1 = CartPoleParams()
"""CartPole-v1's own constants."""


def cartpole_sample_state(rng: np.random.Generator, n: int, low: float, high: float) -> Float64Array:
    """Draw like ``CartPoleEnv.reset`` (``uniform(size=(4,))``) for each column."""
    return rng.uniform(low=low, high=high, size=(4, n))


def cartpole_step(
    state: StateArray,
    actions: IntArray,
    *,
    sutton_barto_reward: bool = False,
    params: CartPoleParams = CARTPOLE_V1,
    force_sign: int = 1,
) -> StepResult:
    """One euler step of ``CartPoleEnv.step`` with ``params``' constants, keeping its operation order;
    ``force_sign=-1`` reverses the push (action 1 pushes left), as swapping the actions would."""
    x, x_dot, theta, theta_dot = state
    total_mass, polemass_length, masspole = params.total_mass, params.polemass_length, params.masspole
    push = params.force_mag if force_sign > 0 else -params.force_mag
    force = np.where(actions == 1, push, -push)
    costheta = np.cos(theta)
    sintheta = np.sin(theta)
    temp = (force + polemass_length * np.square(theta_dot) * sintheta) / total_mass
    thetaacc = (params.gravity * sintheta - costheta * temp) / (
        params.length * (4.0 / 3.0 - masspole * np.square(costheta) / total_mass)
    )
    xacc = temp - polemass_length * thetaacc * costheta / total_mass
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


def cartpole_dynamics(
    *,
    sutton_barto_reward: bool = False,
    params: CartPoleParams = CARTPOLE_V1,
    force_sign: int = 1,
    obs_signs: tuple[int, ...] = (1, 1, 1, 1),
) -> Dynamics:
    """Fresh CartPole dynamics (new space objects, so their RNGs are not shared); the
    observation space does not depend on ``params`` (the failure thresholds are fixed) nor on
    ``obs_signs`` (per-dimension signs of the observation: the space is symmetric)."""
    high = np.array(
        [_CP_X_THRESHOLD * 2, np.inf, _CP_THETA_THRESHOLD * 2, np.inf],
        dtype=np.float32,
    )
    return Dynamics(
        observation_space=spaces.Box(-high, high, dtype=np.float32),
        action_space=spaces.Discrete(2),
        reset_bounds=(-0.05, 0.05),
        sample_state=cartpole_sample_state,
        step=partial(
            cartpole_step, sutton_barto_reward=sutton_barto_reward, params=params, force_sign=force_sign
        ),
        observe=_transposed_float32
        if all(s > 0 for s in obs_signs)
        else partial(_signed_float32, np.array(obs_signs, dtype=np.float32)),
    )


# --- MountainCar-v0 (gymnasium/envs/classic_control/mountain_car.py) ---

_MC_MIN_POSITION = -1.2
_MC_MAX_POSITION = 0.6
_MC_MAX_SPEED = 0.07
_MC_GOAL_POSITION = 0.5
_MC_FORCE = 0.001
_MC_GRAVITY = 0.0025
_MC_DEFAULTS = {"force": _MC_FORCE, "gravity": _MC_GRAVITY}


def mountain_car_sample_state(rng: np.random.Generator, n: int, low: float, high: float) -> Float64Array:
    """Draw like ``MountainCarEnv.reset``: uniform position, zero velocity."""
    return np.stack((rng.uniform(low=low, high=high, size=n), np.zeros(n)))


@dataclass(frozen=True, slots=True)
class MountainCarParams:
    """MountainCar's two physical constants (defaults = MountainCar-v0's), as ``MountainCarEnv`` names them.

    Each must be positive, finite and within a factor :data:`MC_PARAM_FACTOR` of MountainCar-v0's
    (outside, the car either cannot climb at all or leaves the valley in a step or two); the track,
    the speed limit and the goal are MountainCar-v0's whatever the constants.

    Attributes:
        force: The push of actions 0 and 2 (``(action - 1) * force`` per step).
        gravity: The pull of the slope (``cos(3 * position) * -gravity`` per step).
    """

    force: float = _MC_FORCE
    gravity: float = _MC_GRAVITY

    def __post_init__(self) -> None:
        for name in MOUNTAINCAR_PARAM_NAMES:
            value = positive_constant(getattr(self, name), f"MountainCar {name}")
            default = _MC_DEFAULTS[name]
            if not default / MC_PARAM_FACTOR <= value <= default * MC_PARAM_FACTOR:
                raise ValueError(
                    f"MountainCar {name} must lie in [{default / MC_PARAM_FACTOR:g}, "
                    f"{default * MC_PARAM_FACTOR:g}] (a factor {MC_PARAM_FACTOR:g} of MountainCar-v0's "
                    f"{default:g}), got {value!r}"
                )
            object.__setattr__(self, name, value)


MC_PARAM_FACTOR = 10.0
"""How far (as a factor either way) a MountainCar constant may be from MountainCar-v0's."""

MOUNTAINCAR_PARAM_NAMES: tuple[str, ...] = ("force", "gravity")
"""The physics keyword arguments of the MountainCar family (fields of :class:`MountainCarParams`)."""

MOUNTAINCAR_V0 = MountainCarParams()
"""MountainCar-v0's own constants."""

MC_POSITION_MIRROR = -1.0
"""A flipped position observation is ``MC_POSITION_MIRROR - position``: the mirror image about -0.5."""


def mountain_car_step(
    state: StateArray,
    actions: IntArray,
    *,
    goal_velocity: float = 0,
    params: MountainCarParams = MOUNTAINCAR_V0,
    action_sign: int = 1,
) -> StepResult:
    """``MountainCarEnv.step``: clip velocity, then position, then stop at the wall.

    ``action_sign=-1`` plays action ``2 - a`` (pushes swapped), as ``MountainCarFamilyEnv`` does.
    """
    position, velocity = state
    actions = actions if action_sign > 0 else 2 - actions
    velocity = velocity + ((actions - 1) * params.force + np.cos(3 * position) * (-params.gravity))
    new = np.empty_like(state, dtype=np.float64)
    np.clip(velocity, -_MC_MAX_SPEED, _MC_MAX_SPEED, out=new[1])
    np.clip(position + new[1], _MC_MIN_POSITION, _MC_MAX_POSITION, out=new[0])
    new[1, (new[0] == _MC_MIN_POSITION) & (new[1] < 0)] = 0.0
    terminated = (new[0] >= _MC_GOAL_POSITION) & (new[1] >= goal_velocity)
    return new, np.full(terminated.shape, -1.0), terminated


def mountain_car_observe(obs_signs: tuple[int, ...], state: StateArray) -> Float32Array:
    """``(n, 2)`` float32 observations of ``(2, n)`` states, with the family's flips.

    A flipped velocity is ``-velocity``; a flipped position is ``-1 - position`` (the mirror image
    about -0.5, the centre of the start range), so the observation stays a position on a track of
    the same length: ``[-1.6, 0.2]`` instead of ``[-1.2, 0.6]``. Computed in float64, then cast,
    as ``MountainCarFamilyEnv`` does for its single state.
    """
    position, velocity = state
    if obs_signs[0] < 0:
        position = MC_POSITION_MIRROR - position
    if obs_signs[1] < 0:
        velocity = -velocity
    return np.stack((position, velocity), axis=1).astype(np.float32)


def mountain_car_observation_space(obs_signs: tuple[int, ...] = (1, 1)) -> spaces.Box:
    """The Box every observation of a member with ``obs_signs`` lies in (MountainCar-v0's when unflipped).

    The flipped bounds are the flipped track ends through the very operations of
    :func:`mountain_car_observe`, so rounding (monotone) keeps every observation inside.
    """
    ends = np.array([[_MC_MIN_POSITION, _MC_MAX_POSITION], [-_MC_MAX_SPEED, _MC_MAX_SPEED]])
    low, high = mountain_car_observe(obs_signs, ends)
    return spaces.Box(np.minimum(low, high), np.maximum(low, high), dtype=np.float32)


class MountainCarInPlace:
    """:func:`mountain_car_step` on a state it owns, in place: the same float64 operations in the
    same order (so the same bits), without the temporaries. The evaluation hot loop: a bad agent's
    MountainCar episodes all run the full 200 steps.

    ``step(state, actions)`` overwrites ``state`` (``(2, m)``, C-contiguous rows, ``m <= n``) with
    the next state and returns the rewards (a read-only view of a constant buffer) and the
    terminated flags.
    """

    def __init__(
        self,
        n: int,
        *,
        goal_velocity: float = 0,
        params: MountainCarParams = MOUNTAINCAR_V0,
        action_sign: int = 1,
    ) -> None:
        self.goal_velocity = goal_velocity
        self._gravity = -params.gravity
        force = (np.arange(3) - 1) * params.force  # (action - 1) * force, per action
        self._force = force if action_sign > 0 else force[::-1].copy()  # action a plays 2 - a
        self._tmp = np.empty(n)
        self._flag = np.empty(n, dtype=np.bool_)
        self._reward = np.full(n, -1.0)
        self._reward.flags.writeable = False

    def step(self, state: StateArray, actions: IntArray) -> tuple[Float64Array, BoolArray]:
        m = state.shape[1]
        position, velocity = state
        tmp = self._tmp[:m]
        np.multiply(position, 3, out=tmp)
        np.cos(tmp, out=tmp)
        np.multiply(tmp, self._gravity, out=tmp)
        np.add(self._force.take(actions), tmp, out=tmp)
        np.add(velocity, tmp, out=velocity)
        _clip(velocity, -_MC_MAX_SPEED, _MC_MAX_SPEED, out=velocity)
        np.add(position, velocity, out=position)
        _clip(position, _MC_MIN_POSITION, _MC_MAX_POSITION, out=position)
        wall = np.equal(position, _MC_MIN_POSITION, out=self._flag[:m])
        if np.count_nonzero(wall):  # count_nonzero: ~4x cheaper than .any() on small arrays
            velocity[wall & (velocity < 0)] = 0.0
        terminated = position >= _MC_GOAL_POSITION
        if np.count_nonzero(terminated):
            terminated &= velocity >= self.goal_velocity
        return self._reward[:m], terminated


_clip = np.clip if not hasattr(np, "_core") else np._core.umath.clip
"""The ufunc behind ``np.clip`` (same results, without its Python wrapper)."""


def mountain_car_dynamics(
    *,
    goal_velocity: float = 0,
    params: MountainCarParams = MOUNTAINCAR_V0,
    action_sign: int = 1,
    obs_signs: tuple[int, ...] = (1, 1),
) -> Dynamics:
    """Fresh MountainCar-v0 dynamics (new space objects, so their RNGs are not shared), with the
    family's physics and signs (``MountainCarFamily-v0``; the defaults are MountainCar-v0's)."""
    return Dynamics(
        observation_space=mountain_car_observation_space(obs_signs),
        action_space=spaces.Discrete(3),
        reset_bounds=(-0.6, -0.4),
        sample_state=mountain_car_sample_state,
        step=partial(mountain_car_step, goal_velocity=goal_velocity, params=params, action_sign=action_sign),
        observe=_transposed_float32
        if all(s > 0 for s in obs_signs)
        else partial(mountain_car_observe, tuple(obs_signs)),
    )
