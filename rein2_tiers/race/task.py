"""What a race runs on: a plain gymnasium env or one member of a task family, with its threshold.

A task is named like ``--env`` reads it: a gymnasium id (``CartPole-v1``), a named member of a
family (``mirror``, ``acro-flip-spins``, ``mc-flip-both``) or a family id with member kwargs. Its
solve threshold is the env spec's ``reward_threshold`` (a family's is its base env's); its
baselines use the RL Zoo settings of its ``zoo_env``: the env itself, or the family's base env
(``CartPole-v1``, ``Acrobot-v1``, ``MountainCar-v0``: the physics of the family's default member).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from rein2_tiers.errors import ConfigError, Rein2Error
from rein2_tiers.evaluation.greedy import Policy, play
from rein2_tiers.inner.acrobot_family import ACROBOT_FAMILY_ID
from rein2_tiers.inner.family import CARTPOLE_FAMILY_ID
from rein2_tiers.inner.mountaincar_family import MOUNTAINCAR_FAMILY_ID
from rein2_tiers.transfer.families import FAMILIES, bare_id, check_kwargs, family_of, solve_threshold

BASE_ENV = {
    CARTPOLE_FAMILY_ID: "CartPole-v1",
    ACROBOT_FAMILY_ID: "Acrobot-v1",
    MOUNTAINCAR_FAMILY_ID: "MountainCar-v0",
}
"""Family env id -> the env whose RL Zoo settings its baselines use."""


@dataclass(frozen=True)
class Task:
    """One env to race on: ``name`` (the results folder), the env id and kwargs, its threshold."""

    name: str
    env_id: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    member: bool = False
    """A family member (its results carry the member's name and kwargs)."""

    @property
    def threshold(self) -> float:
        return solve_threshold(self.env_id)

    @property
    def zoo_env(self) -> str:
        return BASE_ENV.get(bare_id(self.env_id), self.env_id)

    def play(self, act: Policy, seeds: np.ndarray) -> tuple[np.ndarray, int]:
        """Greedy episodes of ``act`` on this task, one per seed: returns and env steps."""
        return play(act, self.env_id, self.kwargs, seeds)

    def make(self) -> gym.Env[Any, Any]:
        return gym.make(self.env_id, **dict(self.kwargs))


def named_members() -> dict[str, tuple[str, dict[str, Any]]]:
    """Every family's named members (training, held-out, extra): name -> (family env id, kwargs)."""
    members: dict[str, tuple[str, dict[str, Any]]] = {}
    for env_id, family in FAMILIES.items():
        for name, kwargs in family.named().items():
            members.setdefault(name, (env_id, dict(kwargs)))
    return members


def resolve_task(env: str, kwargs: Mapping[str, Any] | None = None) -> Task:
    """``env`` as a task: a member name, a family id (with ``kwargs``), or a gymnasium id."""
    members = named_members()
    if kwargs is None and env in members:
        env_id, member_kwargs = members[env]
        return Task(env, env_id, member_kwargs, member=True)
    if bare_id(env) in FAMILIES:
        family = family_of(env)
        check_kwargs(family, kwargs or {})
        digest = hashlib.sha1(json.dumps(dict(kwargs or {}), sort_keys=True).encode()).hexdigest()[:8]
        prefix = "" if family.env_id == CARTPOLE_FAMILY_ID else f"{family.env_id}-"
        return Task(f"{prefix}kwargs-{digest}", family.env_id, dict(kwargs or {}), member=True)
    if kwargs:
        raise ConfigError("--kwargs", f"member kwargs need a family env ({', '.join(FAMILIES)}), not {env!r}")
    try:
        spec = gym.spec(env)
    except gym.error.Error:
        raise Rein2Error(
            f"--env {env!r}: neither a gymnasium env id nor a family member; members: {', '.join(members)}"
        ) from None
    if spec.reward_threshold is None:
        raise Rein2Error(f"--env {env!r}: its spec has no reward_threshold to race to")
    return Task(env, env)
