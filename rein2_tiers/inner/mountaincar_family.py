"""The MountainCar family: MountainCar-v0 with its physics and signs as env kwargs, a third family.

``MountainCarFamily-v0`` (registered by ``import rein2_tiers``: MountainCar-v0's 200-step limit and
-110 reward threshold) is gymnasium's own ``MountainCarEnv`` with the two constants its ``step``
reads set from keyword arguments (:class:`~rein2_tiers.inner.physics.MountainCarParams`: ``force``,
``gravity``) and two task transforms:

- ``action_sign=-1`` swaps the pushes: action 0 pushes right and action 2 left (action 1, no push,
  is unchanged); the env plays action ``2 - a``.
- ``obs_signs`` (two +-1: position, velocity) flips observation dimensions. A flipped velocity is
  ``-velocity``. MountainCar's position is not centred at 0, so a flipped position is its mirror
  image about -0.5, the centre of the start range: ``-1 - position`` (the sign applied to
  ``position + 0.5``). The flipped track reads ``[-1.6, 0.2]`` with the goal at ``<= -1.5``, and
  the observation space says so (:func:`~rein2_tiers.inner.physics.mountain_car_observation_space`):
  every observation lies in it.

The state (``unwrapped.state``) is the physics' own. Its numpy batch
(:class:`rein2_tiers.inner.batch.MountainCarFamilyEpisodeBatch`) steps the same physics bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.envs.classic_control.mountain_car import MountainCarEnv

from rein2_tiers.inner.family import check_sign, check_sign_vector, copy_members
from rein2_tiers.inner.physics import (
    MOUNTAINCAR_PARAM_NAMES,
    MOUNTAINCAR_V0,
    MountainCarParams,
    mountain_car_observation_space,
    mountain_car_observe,
)

MOUNTAINCAR_FAMILY_ID = "MountainCarFamily-v0"
"""The gymnasium id (also ``"rein2_tiers:MountainCarFamily-v0"``, which imports the package first)."""

MOUNTAINCAR_TRANSFORM_NAMES: tuple[str, ...] = ("action_sign", "obs_signs")
"""The task-transform keyword arguments (beside the physics of ``MOUNTAINCAR_PARAM_NAMES``)."""

MOUNTAINCAR_OBS_DIMS: tuple[str, ...] = ("position", "velocity")


def check_mountaincar_signs(
    action_sign: object = 1, obs_signs: object = (1, 1)
) -> tuple[int, tuple[int, ...]]:
    """Validated ``(action_sign, obs_signs)``: one sign, and a sequence of two, each +-1."""
    return (
        check_sign(action_sign, "MountainCar action_sign"),
        check_sign_vector(obs_signs, "MountainCar obs_signs", MOUNTAINCAR_OBS_DIMS),
    )


class MountainCarFamilyEnv(MountainCarEnv):
    """``MountainCarEnv`` whose constants and signs are keyword arguments (defaults: MountainCar-v0).

    ``force`` and ``gravity`` are set as the instance attributes ``step`` reads; ``action_sign=-1``
    plays action ``2 - a``; ``obs_signs`` flips the observation (reset's and step's) as the module
    docstring says, and ``observation_space`` is the flipped track's Box.
    """

    def __init__(
        self,
        *,
        force: float = MOUNTAINCAR_V0.force,
        gravity: float = MOUNTAINCAR_V0.gravity,
        action_sign: int = 1,
        obs_signs: Sequence[int] = (1, 1),
        render_mode: str | None = None,
    ) -> None:
        # Validate before building anything, so a bad value fails as a plain ValueError/TypeError.
        params = MountainCarParams(force, gravity)
        self.action_sign, self.obs_signs = check_mountaincar_signs(action_sign, obs_signs)
        super().__init__(render_mode=render_mode)
        self.params = params
        self.force, self.gravity = params.force, params.gravity
        self._flipped = min(self.obs_signs) < 0
        if self._flipped:
            self.observation_space = mountain_car_observation_space(self.obs_signs)

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        """MountainCar's observation with the family's flips, from the float64 state as the batch does."""
        if not self._flipped:
            return obs
        return mountain_car_observe(self.obs_signs, np.asarray(self.state, np.float64).reshape(2, 1))[0]

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self.action_sign < 0 and self.action_space.contains(action):
            action = 2 - action
        obs, reward, terminated, truncated, info = super().step(action)
        return self._observe(obs), reward, terminated, truncated, info

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = super().reset(seed=seed, options=options)
        return self._observe(obs), info


# --- Members: one change at a time for training, unseen combinations / physics held out ---

_TRAINING: dict[str, dict[str, Any]] = {
    # One change at a time from MountainCar-v0: the pushes swapped, or one observation dimension
    # flipped, or one constant moved inside MOUNTAINCAR_TRAINING_RANGE.
    "mc-default": {},
    "mc-weak": {"force": 0.0009},
    "mc-slightly-strong": {"force": 0.0011},
    "mc-strong": {"force": 0.0012},
    "mc-light": {"gravity": 0.0022},
    "mc-slightly-light": {"gravity": 0.0024},
    "mc-slightly-heavy": {"gravity": 0.0026},
    "mc-heavy": {"gravity": 0.0028},
    "mc-reversed": {"action_sign": -1},
    "mc-flip-position": {"obs_signs": [-1, 1]},
    "mc-flip-velocity": {"obs_signs": [1, -1]},
}
_HELDOUT: dict[str, dict[str, Any]] = {
    # Two or more changes together (combinations no training member has), and/or physics outside
    # MOUNTAINCAR_TRAINING_RANGE. (Weaker force or heavier gravity than the training range makes
    # the hand-written controller miss -110, so the unseen physics here are the easier side.)
    "mc-reversed-flip-velocity": {"action_sign": -1, "obs_signs": [1, -1]},
    "mc-flip-both": {"obs_signs": [-1, -1]},
    "mc-reversed-strong": {"action_sign": -1, "force": 0.0012},
    "mc-flip-position-strong": {"obs_signs": [-1, 1], "force": 0.0012},
    "mc-very-strong": {"force": 0.0015},
    "mc-flip-velocity-very-strong-very-heavy": {"obs_signs": [1, -1], "force": 0.0015, "gravity": 0.0032},
    "mc-reversed-flip-both-very-light": {"action_sign": -1, "obs_signs": [-1, -1], "gravity": 0.002},
}
MOUNTAINCAR_TRAINING_RANGE: dict[str, tuple[float, float]] = {
    "force": (0.0009, 0.0012),
    "gravity": (0.0022, 0.0028),
}
"""The physics the training members span (min, max per constant)."""


def mountaincar_training_members() -> dict[str, dict[str, Any]]:
    """The training members (name -> ``MountainCarFamily-v0`` kwargs); a fresh copy.

    Each is MountainCar-v0 with at most ONE change (the pushes swapped, one observation dimension
    flipped, or one constant inside :data:`MOUNTAINCAR_TRAINING_RANGE`).
    """
    return copy_members(_TRAINING)


def mountaincar_heldout_members() -> dict[str, dict[str, Any]]:
    """The held-out members (name -> kwargs); a fresh copy.

    Each has a combination of changes no training member has and/or physics outside
    :data:`MOUNTAINCAR_TRAINING_RANGE`; every one is solved (>= -110 over 100 episodes) by a
    hand-written controller adapted with its signs (``tests/test_mountaincar_family.py``).
    """
    return copy_members(_HELDOUT)


def mountaincar_member_env(name: str) -> dict[str, Any]:
    """The ``env:`` mapping of a leaf config for MountainCar member ``name`` (training or held-out)."""
    members = {**_TRAINING, **_HELDOUT}
    if name not in members:
        raise KeyError(f"unknown MountainCar member {name!r}; known: {', '.join(members)}")
    return {"id": MOUNTAINCAR_FAMILY_ID, "kwargs": copy_members(members)[name]}


def mountaincar_signs(kwargs: dict[str, Any]) -> tuple[int, ...]:
    """``(action_sign, *obs_signs)``: the member's sign pattern (8 classes)."""
    sign, obs = check_mountaincar_signs(kwargs.get("action_sign", 1), kwargs.get("obs_signs", (1, 1)))
    return (sign, *obs)


def mountaincar_descriptor(kwargs: dict[str, Any]) -> np.ndarray:
    """A fixed-length float32 vector naming a member (privileged: the env kwargs themselves).

    ``[action_sign, obs_signs (2), log(constant / MountainCar-v0's) for force and gravity]``
    (5 floats): 0 for MountainCar-v0's physics, +-1 signs, about +-1 for physics a factor e away.
    """
    signs = mountaincar_signs(kwargs)
    physics = MountainCarParams(**{k: v for k, v in kwargs.items() if k in MOUNTAINCAR_PARAM_NAMES})
    logs = [np.log(getattr(physics, n) / getattr(MOUNTAINCAR_V0, n)) for n in MOUNTAINCAR_PARAM_NAMES]
    return np.array([*signs, *logs], dtype=np.float32)
