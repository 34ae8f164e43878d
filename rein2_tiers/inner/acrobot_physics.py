"""Acrobot-v1's numpy physics with its physical constants as parameters (``AcrobotFamily-v0``).

gymnasium/envs/classic_control/acrobot.py: "book" dynamics, ``rk4`` over ``[0, dt]``, torque
noise 0. :class:`AcrobotParams` holds the six constants ``AcrobotEnv._dsdt`` reads (defaults:
Acrobot-v1's); the step copies gymnasium's operation order for any of them, so trajectories are
bit-identical to the single env (``tests/test_batched_envs.py``, ``tests/test_acrobot_family.py``).
States are ``(4, n)`` arrays: theta1, theta2, dtheta1, dtheta2.
"""

import math
from dataclasses import dataclass, fields
from functools import partial

import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from rein2_tiers.inner.physics import (
    Dynamics,
    Float32Array,
    Float64Array,
    IntArray,
    StateArray,
    StepResult,
    positive_constant,
)

_AC_DT = 0.2
_AC_G = 9.8
_AC_MAX_VEL_1 = 4 * math.pi
_AC_MAX_VEL_2 = 9 * math.pi


@dataclass(frozen=True, slots=True)
class AcrobotParams:
    """The constants of ``AcrobotEnv._dsdt`` (defaults = Acrobot-v1's; gymnasium's upper-case names).

    The goal height (``-cos(theta1) - cos(theta1 + theta2) > 1``) and the velocity bounds are
    Acrobot-v1's whatever the constants: they are written in angles, not lengths.

    Attributes:
        link_length_1: ``LINK_LENGTH_1``, the first link's length (m).
        link_mass_1: ``LINK_MASS_1`` (kg).
        link_mass_2: ``LINK_MASS_2`` (kg).
        link_com_pos_1: ``LINK_COM_POS_1``, the first link's centre of mass from the pivot (m).
        link_com_pos_2: ``LINK_COM_POS_2``, the second link's, from the joint (m).
        link_moi: ``LINK_MOI``, the moment of inertia of each link.
    """

    link_length_1: float = 1.0
    link_mass_1: float = 1.0
    link_mass_2: float = 1.0
    link_com_pos_1: float = 0.5
    link_com_pos_2: float = 0.5
    link_moi: float = 1.0

    def __post_init__(self) -> None:
        for name in ACROBOT_PARAM_NAMES:
            object.__setattr__(self, name, positive_constant(getattr(self, name), f"Acrobot {name}"))


ACROBOT_PARAM_NAMES: tuple[str, ...] = tuple(f.name for f in fields(AcrobotParams))
"""The physics keyword arguments of the Acrobot family (fields of :class:`AcrobotParams`)."""

ACROBOT_V1 = AcrobotParams()
"""Acrobot-v1's own constants."""

ACROBOT_ENV_ATTRS: dict[str, str] = {name: name.upper() for name in ACROBOT_PARAM_NAMES}
"""Each constant's ``AcrobotEnv`` attribute (``link_moi`` -> ``LINK_MOI``, read for both links)."""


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


def _acrobot_dsdt(y: Float64Array, a: Float64Array, p: AcrobotParams) -> Float64Array:
    """``AcrobotEnv._dsdt`` over columns; each expression copies gymnasium's (constants are Python
    floats there and here, so their products round the same)."""
    m1, m2, l1, lc1, lc2 = p.link_mass_1, p.link_mass_2, p.link_length_1, p.link_com_pos_1, p.link_com_pos_2
    I1 = I2 = p.link_moi  # gymnasium's names
    g, pi = _AC_G, math.pi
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


def acrobot_step(
    state: StateArray, actions: IntArray, *, params: AcrobotParams = ACROBOT_V1, torque_sign: int = 1
) -> StepResult:
    """``AcrobotEnv.step`` (its ``rk4`` with one interval) over columns, with ``params``' constants;
    ``torque_sign=-1`` reverses the torque of actions 0 and 2 (action 1 stays +0.0)."""
    y0 = state.astype(np.float64, copy=False)  # gymnasium's np.append upcasts too
    # AVAIL_TORQUE = [-1.0, 0.0, +1]; reversed: [+1, 0.0, -1.0] (exact, no -0.0 for action 1)
    torque = actions.astype(np.float64) - 1.0 if torque_sign > 0 else 1.0 - actions.astype(np.float64)
    dt = _AC_DT
    dt2 = dt / 2.0
    k1 = _acrobot_dsdt(y0, torque, params)
    k2 = _acrobot_dsdt(y0 + dt2 * k1, torque, params)
    k3 = _acrobot_dsdt(y0 + dt2 * k2, torque, params)
    k4 = _acrobot_dsdt(y0 + dt * k3, torque, params)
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


def _signed_observe(signs: Float32Array, state: StateArray) -> Float32Array:
    """:func:`acrobot_observe` times per-dimension signs (+-1: exact)."""
    obs = acrobot_observe(state)
    obs *= signs
    return obs


def acrobot_dynamics(
    *,
    params: AcrobotParams = ACROBOT_V1,
    torque_sign: int = 1,
    obs_signs: tuple[int, ...] = (1, 1, 1, 1, 1, 1),
) -> Dynamics:
    """Fresh Acrobot dynamics (new space objects, so their RNGs are not shared); Acrobot-v1's
    own functions, unwrapped, for the default arguments. The observation space depends on none
    of them (it is symmetric and in angles)."""
    high = np.array([1.0, 1.0, 1.0, 1.0, _AC_MAX_VEL_1, _AC_MAX_VEL_2], dtype=np.float32)
    default = params == ACROBOT_V1 and torque_sign > 0
    return Dynamics(
        observation_space=spaces.Box(low=-high, high=high, dtype=np.float32),
        action_space=spaces.Discrete(3),
        reset_bounds=(-0.1, 0.1),
        sample_state=acrobot_sample_state,
        step=acrobot_step if default else partial(acrobot_step, params=params, torque_sign=torque_sign),
        observe=acrobot_observe
        if all(s > 0 for s in obs_signs)
        else partial(_signed_observe, np.array(obs_signs, dtype=np.float32)),
    )
