"""The CartPole family: CartPole-v1 with physics and signs as env kwargs, to carry a factory to new tasks.

``CartPoleFamily-v0`` (registered by ``import rein2_tiers``) is gymnasium's own ``CartPoleEnv``
with the five constants ``gravity``, ``masscart``, ``masspole``, ``length`` (half the pole) and
``force_mag`` set from keyword arguments, and two task transforms: ``force_sign=-1`` reverses
the push (action 1 pushes left) and ``obs_signs`` (four +-1) flips observation dimensions
(x, x_dot, theta, theta_dot). Everything else (failure thresholds, spaces, reset, reward, the
500-step limit, the 475 reward threshold) is CartPole-v1's. Its numpy batch
(:class:`rein2_tiers.inner.batch.CartPoleFamilyEpisodeBatch`) steps the same
:class:`~rein2_tiers.inner.physics.CartPoleParams` and signs, bit for bit.

Two member sets: the physics-only *variants* (:func:`cartpole_variants`, the easy case: one
hand-written linear controller solves all of them) and the *hard* family
(:func:`hard_training_members`, :func:`hard_heldout_members`), whose sign transforms make the
best policies differ.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.envs.classic_control.cartpole import CartPoleEnv

from rein2_tiers.inner.physics import CARTPOLE_PARAM_NAMES, CARTPOLE_V1, CartPoleParams

TRANSFORM_NAMES: tuple[str, ...] = ("force_sign", "obs_signs")
"""The task-transform keyword arguments of the family (beside the physics of ``CARTPOLE_PARAM_NAMES``)."""


def check_sign(value: object, what: str) -> int:
    """+1 or -1 from an int/float equal to one of them (YAML gives ints); a clear error naming
    ``what`` (e.g. ``"CartPole force_sign"``) otherwise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{what} must be +1 or -1, got {value!r}")
    if value not in (1, -1):
        raise ValueError(f"{what} must be +1 or -1, got {value!r}")
    return 1 if value == 1 else -1


def check_sign_vector(values: object, what: str, dims: Sequence[str]) -> tuple[int, ...]:
    """One +-1 per name of ``dims`` (a sequence, not a string or a scalar); errors name ``what``."""
    count = {4: "four", 6: "six"}.get(len(dims), str(len(dims)))
    if isinstance(values, str | bytes) or not isinstance(values, Sequence | np.ndarray):
        raise TypeError(f"{what} must be a sequence of {count} +-1, got {values!r}")
    if len(values) != len(dims):
        raise ValueError(f"{what} must have {len(dims)} entries ({', '.join(dims)}), got {values!r}")
    return tuple(check_sign(s, f"{what} entry") for s in values)


def check_signs(force_sign: object = 1, obs_signs: object = (1, 1, 1, 1)) -> tuple[int, tuple[int, ...]]:
    """Validated ``(force_sign, obs_signs)``: one sign, and a sequence of four, each +-1."""
    dims = ("x", "x_dot", "theta", "theta_dot")
    return check_sign(force_sign, "CartPole force_sign"), check_sign_vector(
        obs_signs, "CartPole obs_signs", dims
    )


CARTPOLE_FAMILY_ID = "CartPoleFamily-v0"
"""The gymnasium id (also ``"rein2_tiers:CartPoleFamily-v0"``, which imports the package first)."""


class CartPoleFamilyEnv(CartPoleEnv):
    """``CartPoleEnv`` whose physical constants and signs are keyword arguments (defaults: CartPole-v1).

    ``force_sign=-1`` swaps the actions' pushes; ``obs_signs`` multiplies the observation
    (reset's and step's) per dimension; the state (``unwrapped.state``) is the physics' own.
    The constants are fixed at construction: ``total_mass`` and ``polemass_length`` are
    derived from them here, exactly as ``CartPoleEnv.__init__`` derives its own, so
    assigning one constant afterwards would desynchronise them (build a new env instead).
    """

    def __init__(
        self,
        *,
        gravity: float = CARTPOLE_V1.gravity,
        masscart: float = CARTPOLE_V1.masscart,
        masspole: float = CARTPOLE_V1.masspole,
        length: float = CARTPOLE_V1.length,
        force_mag: float = CARTPOLE_V1.force_mag,
        force_sign: int = 1,
        obs_signs: Sequence[int] = (1, 1, 1, 1),
        sutton_barto_reward: bool = False,
        render_mode: str | None = None,
    ) -> None:
        # Validate before building anything, so a bad value fails as a plain ValueError/TypeError.
        params = CartPoleParams(gravity, masscart, masspole, length, force_mag)
        self.force_sign, self.obs_signs = check_signs(force_sign, obs_signs)
        super().__init__(sutton_barto_reward=sutton_barto_reward, render_mode=render_mode)
        self.params = params
        for name in CARTPOLE_PARAM_NAMES:
            setattr(self, name, getattr(params, name))
        self.total_mass = params.total_mass
        self.polemass_length = params.polemass_length
        self._signs = np.array(self.obs_signs, dtype=np.float32) if min(self.obs_signs) < 0 else None

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """CartPole's step; a reversed force is the other action's push (``-force_mag`` for action 1)."""
        if self.force_sign < 0 and self.action_space.contains(action):
            action = 1 - action
        obs, reward, terminated, truncated, info = super().step(action)
        return self._signed(obs), reward, terminated, truncated, info

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """CartPole's reset, its observation with the family's signs."""
        obs, info = super().reset(seed=seed, options=options)
        return self._signed(obs), info

    def _signed(self, obs: np.ndarray) -> np.ndarray:
        """Each dimension times its sign (exact), as the batch computes it."""
        return obs if self._signs is None else obs * self._signs


_VARIANTS: dict[str, dict[str, float]] = {
    "default": {},
    "long": {"length": 0.75},
    "short": {"length": 0.3},
    "heavy": {"masspole": 0.15},
    "strong": {"force_mag": 14.0},
    "weak": {"force_mag": 7.0},
    "high-gravity": {"gravity": 14.0},
}


def cartpole_variants() -> dict[str, dict[str, float]]:
    """Named physics variants of ``CartPoleFamily-v0`` (name -> env kwargs), for transfer experiments.

    Each changes one constant by at most +-50 % of CartPole-v1's, so the task stays solvable
    with a balancing policy and an untrained DQN's returns stay near CartPole's (~22); "default"
    is CartPole-v1 itself, the natural training task. A fresh dict on every call (callers may
    edit it).
    """
    return {name: dict(kwargs) for name, kwargs in _VARIANTS.items()}


def cartpole_variant_env(name: str) -> dict[str, Any]:
    """The ``env:`` mapping of a leaf config for variant ``name`` (``{id, kwargs}``)."""
    variants = cartpole_variants()
    if name not in variants:
        raise KeyError(f"unknown CartPole variant {name!r}; known: {', '.join(variants)}")
    return {"id": CARTPOLE_FAMILY_ID, "kwargs": variants[name]}


# --- The hard family: sign transforms whose best policies differ, plus physics outside the range ---

_HARD_TRAINING: dict[str, dict[str, Any]] = {
    # One change at a time from CartPole-v1: the force reversed, or one observation sign flipped,
    # with physics inside HARD_TRAINING_RANGE.
    "default": {},
    "long": {"length": 0.75},
    "weak": {"force_mag": 7.0},
    "reversed": {"force_sign": -1},
    "reversed-short": {"force_sign": -1, "length": 0.3},
    "flip-angle": {"obs_signs": [1, 1, -1, 1]},
    "flip-angle-strong": {"obs_signs": [1, 1, -1, 1], "force_mag": 14.0},
    "flip-spin": {"obs_signs": [1, 1, 1, -1]},
    "flip-spin-heavy": {"obs_signs": [1, 1, 1, -1], "masspole": 0.15},
    "flip-cart": {"obs_signs": [-1, 1, 1, 1]},
    "flip-speed-high-gravity": {"obs_signs": [1, -1, 1, 1], "gravity": 12.0},
}
_HARD_HELDOUT: dict[str, dict[str, Any]] = {
    # Two or more changes together (sign combinations no training member has), and/or physics
    # outside HARD_TRAINING_RANGE.
    "flip-angle-spin": {"obs_signs": [1, 1, -1, -1]},
    "reversed-angle-long": {"force_sign": -1, "obs_signs": [1, 1, -1, 1], "length": 1.0},
    "reversed-spin-weak": {"force_sign": -1, "obs_signs": [1, 1, 1, -1], "force_mag": 5.0},
    "mirror": {"force_sign": -1, "obs_signs": [-1, -1, -1, -1]},
    "flip-cart-angle-heavy": {"obs_signs": [-1, 1, -1, 1], "masscart": 2.0},
    "flip-speed-spin-jupiter": {"obs_signs": [1, -1, 1, -1], "gravity": 15.0},
    "long-heavy-pole": {"length": 1.0, "masspole": 0.3},
    "reversed-tiny-strong": {"force_sign": -1, "length": 0.2, "force_mag": 18.0},
}
HARD_TRAINING_RANGE: dict[str, tuple[float, float]] = {
    "gravity": (9.8, 12.0),
    "masscart": (1.0, 1.0),
    "masspole": (0.1, 0.15),
    "length": (0.3, 0.75),
    "force_mag": (7.0, 14.0),
}
"""The physics the hard family's training members span (min, max per constant)."""


def hard_training_members() -> dict[str, dict[str, Any]]:
    """The hard family's training members (name -> ``CartPoleFamily-v0`` kwargs); a fresh copy.

    Each is CartPole-v1 with ONE change of sign (the force reversed, or one observation
    dimension flipped) and physics inside :data:`HARD_TRAINING_RANGE`. The balancing policies
    differ: a policy that solves "default" scores ~9-37 on "reversed", "flip-angle" and
    "flip-spin" (``tests/test_cartpole_family.py``).
    """
    return copy_members(_HARD_TRAINING)


def hard_heldout_members() -> dict[str, dict[str, Any]]:
    """The hard family's held-out members (name -> kwargs); a fresh copy.

    Each has a sign combination no training member has (two or more changes together) and/or
    physics outside :data:`HARD_TRAINING_RANGE`; every one is solved at 500 by the linear
    controller ``effective_signs(kwargs) * (0, 0.5, 10, 2)``, so each is solvable by one agent.
    """
    return copy_members(_HARD_HELDOUT)


def hard_member_env(name: str) -> dict[str, Any]:
    """The ``env:`` mapping of a leaf config for hard member ``name`` (training or held-out)."""
    members = {**_HARD_TRAINING, **_HARD_HELDOUT}
    if name not in members:
        raise KeyError(f"unknown hard CartPole member {name!r}; known: {', '.join(members)}")
    return {"id": CARTPOLE_FAMILY_ID, "kwargs": copy_members(members)[name]}


def effective_signs(kwargs: dict[str, Any]) -> tuple[int, ...]:
    """``force_sign * obs_signs``: what a policy sees of a member's signs.

    Mirroring the cart (every state variable and the force negated) leaves CartPole's
    dynamics unchanged, so ``(force_sign, obs_signs)`` and ``(-force_sign, -obs_signs)`` are
    the same task; the product names the task (16 classes) and a linear controller ``w`` for
    CartPole-v1 becomes ``effective_signs * w``.
    """
    sign, obs = check_signs(kwargs.get("force_sign", 1), kwargs.get("obs_signs", (1, 1, 1, 1)))
    return tuple(sign * s for s in obs)


def task_descriptor(kwargs: dict[str, Any]) -> np.ndarray:
    """A fixed-length float32 vector naming a member (privileged: the env kwargs themselves).

    ``[force_sign, obs_signs (4), log(constant / CartPole-v1's) for the five physics constants]``:
    0 for CartPole-v1's physics, +-1 signs, about +-1 for physics a factor e away.
    """
    sign, obs = check_signs(kwargs.get("force_sign", 1), kwargs.get("obs_signs", (1, 1, 1, 1)))
    physics = CartPoleParams(**{k: v for k, v in kwargs.items() if k in CARTPOLE_PARAM_NAMES})
    logs = [np.log(getattr(physics, n) / getattr(CARTPOLE_V1, n)) for n in CARTPOLE_PARAM_NAMES]
    return np.array([sign, *obs, *logs], dtype=np.float32)


def copy_members(members: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """A deep-enough copy of name -> kwargs (lists of signs included), so callers may edit theirs."""
    return {
        name: {k: list(v) if isinstance(v, list) else v for k, v in kw.items()}
        for name, kw in members.items()
    }
