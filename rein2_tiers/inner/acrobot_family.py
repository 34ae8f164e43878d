"""The Acrobot family: Acrobot-v1 with its physics and signs as env kwargs, a second hard family.

``AcrobotFamily-v0`` (registered by ``import rein2_tiers``: Acrobot-v1's 500-step limit and -100
reward threshold) is gymnasium's own ``AcrobotEnv`` with the six constants its ``_dsdt`` reads set
from keyword arguments (:class:`~rein2_tiers.inner.acrobot_physics.AcrobotParams`) and two task
transforms: ``torque_sign=-1`` reverses the torque of actions 0 and 2, and ``obs_signs`` (six +-1)
flips observation dimensions (cos1, sin1, cos2, sin2, dtheta1, dtheta2). Its numpy batch
(:class:`rein2_tiers.inner.batch.AcrobotFamilyEpisodeBatch`) steps the same physics bit for bit.

Mirror symmetry: negating the whole state (both angles and both velocities) and the torque maps
Acrobot's dynamics, start distribution and goal onto themselves; in the observation the mirror
negates sin1, sin2, dtheta1 and dtheta2 (:data:`MIRROR_SIGNS`). So a member with
``torque_sign=-1`` is the member with ``torque_sign=+1`` and ``obs_signs * MIRROR_SIGNS``:
:func:`acrobot_effective_signs` names the task (64 classes).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.envs.classic_control.acrobot import AcrobotEnv

from rein2_tiers.inner.acrobot_physics import (
    ACROBOT_ENV_ATTRS,
    ACROBOT_PARAM_NAMES,
    ACROBOT_V1,
    AcrobotParams,
)
from rein2_tiers.inner.family import check_sign, check_sign_vector, copy_members

ACROBOT_FAMILY_ID = "AcrobotFamily-v0"
"""The gymnasium id (also ``"rein2_tiers:AcrobotFamily-v0"``, which imports the package first)."""

ACROBOT_TRANSFORM_NAMES: tuple[str, ...] = ("torque_sign", "obs_signs")
"""The task-transform keyword arguments (beside the physics of ``ACROBOT_PARAM_NAMES``)."""

ACROBOT_OBS_DIMS: tuple[str, ...] = ("cos1", "sin1", "cos2", "sin2", "dtheta1", "dtheta2")
MIRROR_SIGNS: tuple[int, ...] = (1, -1, 1, -1, -1, -1)
"""What negating the state does to an observation: cosines stay, sines and velocities flip."""


def check_acrobot_signs(
    torque_sign: object = 1, obs_signs: object = (1, 1, 1, 1, 1, 1)
) -> tuple[int, tuple[int, ...]]:
    """Validated ``(torque_sign, obs_signs)``: one sign, and a sequence of six, each +-1."""
    return (
        check_sign(torque_sign, "Acrobot torque_sign"),
        check_sign_vector(obs_signs, "Acrobot obs_signs", ACROBOT_OBS_DIMS),
    )


class AcrobotFamilyEnv(AcrobotEnv):
    """``AcrobotEnv`` whose physical constants and signs are keyword arguments (defaults: Acrobot-v1).

    The constants are set as instance attributes under gymnasium's names (``LINK_MASS_1``, ...),
    which ``_dsdt`` reads; ``torque_sign=-1`` reverses ``AVAIL_TORQUE``; ``obs_signs`` multiplies
    the observation (reset's and step's). The state (``unwrapped.state``) is the physics' own.
    """

    def __init__(
        self,
        *,
        link_length_1: float = ACROBOT_V1.link_length_1,
        link_mass_1: float = ACROBOT_V1.link_mass_1,
        link_mass_2: float = ACROBOT_V1.link_mass_2,
        link_com_pos_1: float = ACROBOT_V1.link_com_pos_1,
        link_com_pos_2: float = ACROBOT_V1.link_com_pos_2,
        link_moi: float = ACROBOT_V1.link_moi,
        torque_sign: int = 1,
        obs_signs: Sequence[int] = (1, 1, 1, 1, 1, 1),
        render_mode: str | None = None,
    ) -> None:
        # Validate before building anything, so a bad value fails as a plain ValueError/TypeError.
        params = AcrobotParams(
            link_length_1, link_mass_1, link_mass_2, link_com_pos_1, link_com_pos_2, link_moi
        )
        self.torque_sign, self.obs_signs = check_acrobot_signs(torque_sign, obs_signs)
        super().__init__(render_mode=render_mode)
        self.params = params
        for name, attr in ACROBOT_ENV_ATTRS.items():
            setattr(self, attr, getattr(params, name))
        if self.torque_sign < 0:
            self.AVAIL_TORQUE = [1.0, 0.0, -1.0]
        self._signs = np.array(self.obs_signs, dtype=np.float32) if min(self.obs_signs) < 0 else None

    def _get_ob(self) -> np.ndarray:
        """Acrobot's observation times the family's signs (exact), as the batch computes it."""
        obs = super()._get_ob()
        return obs if self._signs is None else obs * self._signs


# --- Members: one change at a time for training, unseen combinations / physics held out ---

_TRAINING: dict[str, dict[str, Any]] = {
    # One change at a time from Acrobot-v1: the torque reversed, or one observation sign flipped,
    # with physics inside ACROBOT_TRAINING_RANGE.
    "acro-default": {},
    "acro-heavy-tip": {"link_mass_2": 1.25},
    "acro-light-base": {"link_mass_1": 0.8},
    "acro-long-base": {"link_length_1": 1.15},
    "acro-reversed": {"torque_sign": -1},
    "acro-reversed-stiff": {"torque_sign": -1, "link_moi": 1.25},
    "acro-flip-spin2": {"obs_signs": [1, 1, 1, 1, 1, -1]},
    "acro-flip-spin2-short": {"obs_signs": [1, 1, 1, 1, 1, -1], "link_length_1": 0.85},
    "acro-flip-spin1": {"obs_signs": [1, 1, 1, 1, -1, 1]},
    "acro-flip-sin1": {"obs_signs": [1, -1, 1, 1, 1, 1]},
    "acro-flip-sin2-loose": {"obs_signs": [1, 1, 1, -1, 1, 1], "link_moi": 0.8},
    "acro-flip-cos1-far-tip": {"obs_signs": [-1, 1, 1, 1, 1, 1], "link_com_pos_2": 0.6},
}
_HELDOUT: dict[str, dict[str, Any]] = {
    # Two or more sign changes together (combinations no training member has), and/or physics
    # outside ACROBOT_TRAINING_RANGE.
    "acro-flip-spins": {"obs_signs": [1, 1, 1, 1, -1, -1]},
    "acro-reversed-spin2": {"torque_sign": -1, "obs_signs": [1, 1, 1, 1, 1, -1]},
    "acro-mirror": {"torque_sign": -1, "obs_signs": list(MIRROR_SIGNS)},
    "acro-flip-sines-light-tip": {"obs_signs": [1, -1, 1, -1, 1, 1], "link_mass_2": 0.6},
    "acro-reversed-cos1-loose": {"torque_sign": -1, "obs_signs": [-1, 1, 1, 1, 1, 1], "link_moi": 0.6},
    "acro-short-base": {"link_length_1": 0.7},
    "acro-flip-spin2-light-base": {"obs_signs": [1, 1, 1, 1, 1, -1], "link_mass_1": 0.6},
    "acro-flip-cos2-far-tip": {"obs_signs": [1, 1, -1, 1, 1, 1], "link_com_pos_2": 0.7},
}
ACROBOT_TRAINING_RANGE: dict[str, tuple[float, float]] = {
    "link_length_1": (0.85, 1.15),
    "link_mass_1": (0.8, 1.0),
    "link_mass_2": (1.0, 1.25),
    "link_com_pos_1": (0.5, 0.5),
    "link_com_pos_2": (0.5, 0.6),
    "link_moi": (0.8, 1.25),
}
"""The physics the training members span (min, max per constant)."""


def acrobot_training_members() -> dict[str, dict[str, Any]]:
    """The training members (name -> ``AcrobotFamily-v0`` kwargs); a fresh copy.

    Each is Acrobot-v1 with at most ONE change of sign (the torque reversed, or one observation
    dimension flipped) and physics inside :data:`ACROBOT_TRAINING_RANGE`. The swing-up policies
    differ: the default member's solver never reaches the goal (-500) on "acro-reversed" and
    "acro-flip-spin2" (``docs/record/families.md``, "The Acrobot family").
    """
    return copy_members(_TRAINING)


def acrobot_heldout_members() -> dict[str, dict[str, Any]]:
    """The held-out members (name -> kwargs); a fresh copy.

    Each has a sign combination no training member has (two or more changes together) and/or
    physics outside :data:`ACROBOT_TRAINING_RANGE`; every one is solved (>= -100 over 100
    episodes) by a linear controller with its :func:`acrobot_effective_signs`
    (``tests/test_acrobot_family.py``).
    """
    return copy_members(_HELDOUT)


def acrobot_member_env(name: str) -> dict[str, Any]:
    """The ``env:`` mapping of a leaf config for Acrobot member ``name`` (training or held-out)."""
    members = {**_TRAINING, **_HELDOUT}
    if name not in members:
        raise KeyError(f"unknown Acrobot member {name!r}; known: {', '.join(members)}")
    return {"id": ACROBOT_FAMILY_ID, "kwargs": copy_members(members)[name]}


def acrobot_effective_signs(kwargs: dict[str, Any]) -> tuple[int, ...]:
    """``obs_signs``, times :data:`MIRROR_SIGNS` when the torque is reversed: the member's class.

    A member with ``torque_sign=-1`` seen through the mirror (state negated) is Acrobot with the
    normal torque and observation signs ``obs_signs * MIRROR_SIGNS``, so two members with equal
    effective signs (and physics) are the same task, and a linear controller ``W`` (columns per
    observation dimension) for Acrobot-v1 becomes ``W * effective_signs`` on a member.
    """
    sign, obs = check_acrobot_signs(kwargs.get("torque_sign", 1), kwargs.get("obs_signs", (1,) * 6))
    return obs if sign > 0 else tuple(s * m for s, m in zip(obs, MIRROR_SIGNS, strict=True))


def acrobot_descriptor(kwargs: dict[str, Any]) -> np.ndarray:
    """A fixed-length float32 vector naming a member (privileged: the env kwargs themselves).

    ``[torque_sign, obs_signs (6), log(constant / Acrobot-v1's) for the six physics constants]``
    (13 floats): 0 for Acrobot-v1's physics, +-1 signs, about +-1 for physics a factor e away.
    """
    sign, obs = check_acrobot_signs(kwargs.get("torque_sign", 1), kwargs.get("obs_signs", (1,) * 6))
    physics = AcrobotParams(**{k: v for k, v in kwargs.items() if k in ACROBOT_PARAM_NAMES})
    logs = [np.log(getattr(physics, n) / getattr(ACROBOT_V1, n)) for n in ACROBOT_PARAM_NAMES]
    return np.array([sign, *obs, *logs], dtype=np.float32)


def acrobot_probe_signs(obs: np.ndarray, k: int) -> np.ndarray:
    """A member's effective signs (:func:`acrobot_effective_signs`) read from a probe episode.

    ``obs``: the probe's observations, (2k + 1, 6): the reset one, then k steps of torque +1 and k of
    torque -1. Each sign comes from a relation the physics cannot change: both links start within
    0.1 rad of hanging down, so each cosine reads about +1 unflipped; joint 2 turns with the torque in
    the first phase, and link 1 answers the reversal of the torque in the second phase; a velocity is
    the rate of its angle, so ``d(sin) = cos * velocity * dt`` fixes its sign relative to the sine's.
    """
    cos1, sin1, cos2, sin2, vel1, vel2 = np.asarray(obs, np.float64).T
    signs = np.ones(6)
    signs[0], signs[2] = _sign(cos1[0]), _sign(cos2[0])
    signs[3] = _sign(sin2[k] - sin2[0])
    signs[1] = _sign((sin1[2 * k] - sin1[k]) - (sin1[k] - sin1[0]))
    for v, (vel, sin, cos, s, c) in {4: (vel1, sin1, cos1, 1, 0), 5: (vel2, sin2, cos2, 3, 2)}.items():
        rate = np.diff(sin) * (cos[:-1] + cos[1:]) * (vel[:-1] + vel[1:])  # its sign: sin's * cos's * vel's
        signs[v] = _sign(rate.sum()) * signs[s] * signs[c]
    return signs.astype(np.float32)


def _sign(x: float) -> float:
    """+1 or -1 (a probe that did not move reads as unflipped)."""
    return -1.0 if x < 0 else 1.0
