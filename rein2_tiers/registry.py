"""Name -> object tables for every extension point, imported lazily.

Each table maps a short name (used in YAML) to ``"module:attr"``; ``register`` lets a
plugin add its own entry, with an object or a ``"module:attr"`` string.
"""

from __future__ import annotations

import importlib
from typing import Any, Literal

from rein2_tiers.errors import UnknownNameError

Kind = Literal["algorithm", "strategy", "backend", "study_function"]

_TABLES: dict[str, dict[str, Any]] = {
    "algorithm": {
        "dqn": "stable_baselines3:DQN",
        "ppo": "stable_baselines3:PPO",
        "a2c": "stable_baselines3:A2C",
        "sac": "stable_baselines3:SAC",
        "td3": "stable_baselines3:TD3",
        "ddpg": "stable_baselines3:DDPG",
    },
    "strategy": {
        "random": "rein2_tiers.strategies.subsets:RandomSubset",
        "layerwise": "rein2_tiers.strategies.subsets:LayerwiseSubset",
        "output_first": "rein2_tiers.strategies.subsets:OutputFirstSubset",
        "full": "rein2_tiers.strategies.subsets:FullSubset",
    },
    "backend": {
        "serial": "rein2_tiers.evaluation.serial:SerialBackend",
        "vector": "rein2_tiers.evaluation.vector:VectorBackend",
        "ray": "rein2_tiers.evaluation.ray:RayBackend",
    },
    # What a ``kind: transfer`` study file's ``run:`` may name: a function of one argument, a pydantic
    # model (its annotation) that validates the file's ``args``.
    "study_function": {
        "race": "rein2_tiers.race.api:run_race",
        "transfer-tops": "rein2_tiers.experiments.tops:run_tops",
        "transfer-adapt": "rein2_tiers.experiments.adapt:run_adapt",
        "transfer-race": "rein2_tiers.experiments.new_task:run_new_task_study",
        "cross-seed": "rein2_tiers.experiments.cross_seed:run_cross_seed",
        "cross-seed-reach": "rein2_tiers.experiments.cross_seed_reach:run_cross_seed_reach",
        "cross-seed-writer": "rein2_tiers.experiments.cross_seed_writer:run_cross_seed_writer",
        "one-agent": "rein2_tiers.experiments.one_agent:run_one_agent",
        "three-tier-families": "rein2_tiers.experiments.three_tier:run_three_tier",
        "three-tier-report": "rein2_tiers.experiments.three_tier:run_three_tier_report",
        "transfer-paired": "rein2_tiers.experiments.paired:run_paired",
        "transfer-report": "rein2_tiers.experiments.report:run_report",
    },
}


# The action spaces each built-in algorithm can act in (SB3 asserts this deep in its constructor;
# checking it first gives an error with the YAML path). Names of gymnasium.spaces classes.
_ACTION_SPACES: dict[str, tuple[str, ...]] = {
    "dqn": ("Discrete",),
    "ppo": ("Box", "Discrete", "MultiDiscrete", "MultiBinary"),
    "a2c": ("Box", "Discrete", "MultiDiscrete", "MultiBinary"),
    "sac": ("Box",),
    "td3": ("Box",),
    "ddpg": ("Box",),
}


def action_spaces(algo: str) -> tuple[type, ...] | None:
    """The gymnasium space classes a registered algorithm acts in; None when unknown (plugins)."""
    from gymnasium import spaces

    names_ = _ACTION_SPACES.get(algo.lower())
    return None if names_ is None else tuple(getattr(spaces, n) for n in names_)


def names(kind: Kind) -> list[str]:
    """The registered names of one kind, sorted (for error messages and docs)."""
    return sorted(_TABLES[kind])


def is_registered(kind: Kind, name: str) -> bool:
    return name.lower() in _TABLES[kind]


def register(kind: Kind, name: str, target: Any) -> None:
    """Add (or replace) an entry; ``target`` is an object or a ``"module:attr"`` string."""
    _table(kind)[name.lower()] = target
    if kind == "algorithm":
        _ACTION_SPACES.pop(name.lower(), None)  # a replaced algorithm is checked by SB3 itself


def _table(kind: str) -> dict[str, Any]:
    if kind not in _TABLES:
        raise UnknownNameError(f"unknown registry kind {kind!r}; known: {', '.join(_TABLES)}")
    return _TABLES[kind]


def resolve(kind: Kind, name: str) -> Any:
    """Return the object registered under ``name``, importing its module on first use."""
    try:
        target = _table(kind)[name.lower()]
    except KeyError:
        raise UnknownNameError(f"unknown {kind} {name!r}; known: {', '.join(names(kind))}") from None
    if isinstance(target, str):
        module_name, _, attr = target.partition(":")
        target = getattr(importlib.import_module(module_name), attr)
    return target
