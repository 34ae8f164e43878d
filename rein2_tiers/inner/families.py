"""What a conditioned top needs to know of a task family, looked up by the template leaf's env id.

One :class:`TaskFamily` per family env: its named members (training, held-out, and extra names
that ``resolve`` accepts), its privileged descriptor, the probe's per-feature scales, and the
solve threshold (the env spec's ``reward_threshold``: CartPole 475, Acrobot -100, MountainCar
-110). Nothing in ``rein2_tiers.transfer`` assumes CartPole beyond this table.

The probe's scales (``probe_scale``) are each feature's typical magnitude on the family's default
member (``k`` = 5 pushes per direction, averaged over seeds), so the default task's features read
about +-1; they are constants measured once (see each entry) so that a context never depends on
the seeds it was measured with.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from rein2_tiers import paper_values
from rein2_tiers.errors import ConfigError
from rein2_tiers.inner.acrobot_family import (
    ACROBOT_FAMILY_ID,
    ACROBOT_TRANSFORM_NAMES,
    acrobot_descriptor,
    acrobot_effective_signs,
    acrobot_heldout_members,
    acrobot_probe_signs,
    acrobot_training_members,
)
from rein2_tiers.inner.acrobot_physics import ACROBOT_PARAM_NAMES
from rein2_tiers.inner.family import (
    TRANSFORM_NAMES,
    cartpole_variants,
    effective_signs,
    hard_heldout_members,
    hard_training_members,
    task_descriptor,
)
from rein2_tiers.inner.mountaincar_family import (
    MOUNTAINCAR_FAMILY_ID,
    MOUNTAINCAR_TRANSFORM_NAMES,
    mountaincar_descriptor,
    mountaincar_heldout_members,
    mountaincar_signs,
    mountaincar_training_members,
)
from rein2_tiers.inner.physics import CARTPOLE_PARAM_NAMES, MOUNTAINCAR_PARAM_NAMES

Members = Callable[[], dict[str, dict[str, Any]]]


def _none() -> dict[str, dict[str, Any]]:
    return {}


@dataclass(frozen=True)
class TaskFamily:
    """One family env as the conditioned top sees it."""

    env_id: str
    training: Members
    heldout: Members
    descriptor: Callable[[dict[str, Any]], np.ndarray]
    descriptor_size: int
    kwarg_names: frozenset[str]
    """The env kwargs a descriptor can describe (others are a ``ConfigError``)."""
    probe_scale: np.ndarray
    """Per probe feature (the two phases' observation changes): its magnitude on the default member."""
    extra: Members = _none
    """Further named members ``resolve`` accepts (not in the study's held-out/training groups)."""
    signs: Callable[[dict[str, Any]], tuple[int, ...]] | None = None
    """A member's sign pattern for the tables (``None``: the family has no such notion)."""
    read_signs: Callable[[np.ndarray, int], np.ndarray] | None = None
    """Reads a member's effective sign per observation dimension from a probe episode's observations
    ((2k + 1, dims), then k); ``None``: the family's task changes are not pure sign flips."""
    screen_cut: int | None = None
    """Episode steps after which an episode can no longer score >= the threshold, whatever follows
    (``None``: no such bound, e.g. CartPole, whose return grows with length). Screening may stop an
    episode there: it changes no per-episode verdict, only the steps it costs."""

    @property
    def threshold(self) -> float:
        """The solve threshold: the env spec's ``reward_threshold``."""
        return solve_threshold(self.env_id)

    def named(self) -> dict[str, dict[str, Any]]:
        """Every member by name: the extras, the training and the held-out members."""
        return {**self.extra(), **self.training(), **self.heldout()}


# CartPole-v1's observation change over each probe phase (k = 5; action 1 then 0), seed-averaged
# magnitudes: (x, x_dot, theta, theta_dot) for the first phase, then the second.
CARTPOLE_PROBE_SCALE = np.array([0.045, 0.98, 0.06, 1.5, 0.07, 0.97, 0.1, 1.3], np.float64)

# Pushing right for k steps moves the cart right and tips the pole left on every CartPole physics.
CARTPOLE_PUSH_SIGNS = np.array([1.0, 1.0, -1.0, -1.0])


def cartpole_probe_signs(obs: np.ndarray, k: int) -> np.ndarray:
    """A member's effective signs (``effective_signs``) from a probe episode: the first phase's change
    of each observation, against the direction CartPole-v1's changes take."""
    change = np.asarray(obs, np.float64)[k] - np.asarray(obs, np.float64)[0]
    return np.where(change * CARTPOLE_PUSH_SIGNS < 0, -1.0, 1.0).astype(np.float32)


CARTPOLE = TaskFamily(
    env_id="CartPoleFamily-v0",
    training=hard_training_members,
    heldout=hard_heldout_members,
    descriptor=task_descriptor,
    descriptor_size=1 + 4 + len(CARTPOLE_PARAM_NAMES),
    kwarg_names=frozenset({*CARTPOLE_PARAM_NAMES, *TRANSFORM_NAMES, "max_episode_steps"}),
    probe_scale=CARTPOLE_PROBE_SCALE,
    extra=cartpole_variants,
    signs=effective_signs,
    read_signs=cartpole_probe_signs,
)

# Acrobot-v1's observation change over each probe phase (k = 5; torque +1 then -1), magnitudes averaged
# over reset seeds 0-199 on AcrobotFamily-v0's default member (= Acrobot-v1): (cos1, sin1, cos2, sin2,
# dtheta1, dtheta2) for the first phase, then the second. The cosines move at second order (small scales).
ACROBOT_PROBE_SCALE = np.array(
    [0.012, 0.17, 0.11, 0.45, 0.11, 0.33, 0.043, 0.49, 0.15, 1.12, 0.28, 1.43], np.float64
)

ACROBOT = TaskFamily(
    env_id=ACROBOT_FAMILY_ID,
    training=acrobot_training_members,
    heldout=acrobot_heldout_members,
    descriptor=acrobot_descriptor,
    descriptor_size=1 + 6 + len(ACROBOT_PARAM_NAMES),
    kwarg_names=frozenset({*ACROBOT_PARAM_NAMES, *ACROBOT_TRANSFORM_NAMES, "max_episode_steps"}),
    probe_scale=ACROBOT_PROBE_SCALE,
    signs=acrobot_effective_signs,
    read_signs=acrobot_probe_signs,
    # Acrobot pays -1 per step and 0 for the goal step: an episode that reaches the goal at step L
    # returns -(L - 1), one still running after 101 steps returns <= -101 < -100 whatever follows.
    screen_cut=101,
)

# MountainCar-v0's observation change over each probe phase (k = 5; push right then left), magnitudes
# averaged over reset seeds 0-199 on MountainCarFamily-v0's default member (= MountainCar-v0):
# (position, velocity) for the first phase, then the second.
MOUNTAINCAR_PROBE_SCALE = np.array([0.011, 0.0037, 0.014, 0.0067], np.float64)

MOUNTAINCAR = TaskFamily(
    env_id=MOUNTAINCAR_FAMILY_ID,
    training=mountaincar_training_members,
    heldout=mountaincar_heldout_members,
    descriptor=mountaincar_descriptor,
    descriptor_size=1 + 2 + len(MOUNTAINCAR_PARAM_NAMES),
    kwarg_names=frozenset({*MOUNTAINCAR_PARAM_NAMES, *MOUNTAINCAR_TRANSFORM_NAMES, "max_episode_steps"}),
    probe_scale=MOUNTAINCAR_PROBE_SCALE,
    signs=mountaincar_signs,
    # MountainCar pays -1 per step, the goal step included: an episode that reaches the goal at step L
    # returns -L, one still running after 110 steps returns <= -111 < -110 whatever follows (and one
    # cut at 111 steps returns -111, below the threshold too).
    screen_cut=111,
)

FAMILIES: dict[str, TaskFamily] = {
    CARTPOLE.env_id: CARTPOLE,
    ACROBOT.env_id: ACROBOT,
    MOUNTAINCAR.env_id: MOUNTAINCAR,
}


def bare_id(env_id: str) -> str:
    """``"rein2_tiers:CartPoleFamily-v0"`` -> ``"CartPoleFamily-v0"``."""
    return env_id.split(":", 1)[-1]


def family_of(env_id: str | None) -> TaskFamily:
    """The family of a leaf env id; a ``ConfigError`` naming the known ones otherwise."""
    family = FAMILIES.get(bare_id(env_id or ""))
    if family is None:
        known = ", ".join(FAMILIES)
        raise ConfigError("run.hierarchy", f"no task family for leaf env {env_id!r}; known: {known}")
    return family


def solve_threshold(env_id: str) -> float:
    """The env spec's ``reward_threshold`` (the score a confirmed solver must reach)."""
    threshold = paper_values.solve_threshold(env_id)
    if threshold is None:
        raise ConfigError("run.hierarchy", f"env {env_id!r} has no reward_threshold to race to")
    return float(threshold)


def resolve_member(family: TaskFamily, member: str | Mapping[str, Any], where: str) -> dict[str, Any]:
    """A member's env kwargs (a name of ``family``'s, or kwargs its descriptor describes); errors name
    ``where``."""
    if isinstance(member, str):
        named = family.named()
        if member not in named:
            known = ", ".join(named)
            raise ConfigError(where, f"unknown member {member!r} of {family.env_id}; known: {known}")
        return dict(named[member])
    try:
        check_kwargs(family, member)
    except ConfigError as err:
        raise ConfigError(where, err.message) from None
    return dict(member)


def check_kwargs(family: TaskFamily, kwargs: Mapping[str, Any]) -> None:
    """A ``ConfigError`` for kwargs the family's descriptor cannot describe."""
    unknown = set(kwargs) - family.kwarg_names
    if unknown:
        raise ConfigError(
            "kwargs",
            f"{family.env_id} takes no kwargs {sorted(unknown)} (no descriptor for kwargs of those names); "
            f"it takes {sorted(family.kwarg_names)}",
        )


__all__ = [
    "ACROBOT",
    "CARTPOLE",
    "FAMILIES",
    "MOUNTAINCAR",
    "TaskFamily",
    "bare_id",
    "check_kwargs",
    "family_of",
    "resolve_member",
    "solve_threshold",
]
