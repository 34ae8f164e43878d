"""rein2_tiers: RL agents that give birth to prepared RL agents (REIN-2 and its factory).

Importing the package is light (no torch, SB3 or PettingZoo): the public names below load
their module on first use. It registers ``Rein2Outer-v0`` with gymnasium, so
``gymnasium.make("rein2_tiers:Rein2Outer-v0", config="configs/cartpole_ppo_dqn.yaml")``
builds the outer environment of a config's top meta-learner, and ``CartPoleFamily-v0``:
CartPole-v1 with its physics as kwargs, ``gymnasium.make("rein2_tiers:CartPoleFamily-v0",
length=0.8, masspole=0.2, gravity=12.0, force_mag=8.0)`` (:mod:`rein2_tiers.inner.family`), and
``AcrobotFamily-v0``, Acrobot-v1 with its physics and signs as kwargs
(:mod:`rein2_tiers.inner.acrobot_family`), and ``MountainCarFamily-v0``, MountainCar-v0 with its
physics and signs as kwargs (:mod:`rein2_tiers.inner.mountaincar_family`).

PettingZoo surface, as a PettingZoo env module has it: ``rein2_tiers.parallel_env(config)``
(a ``ParallelEnv``) and ``rein2_tiers.env(config)`` (its AEC form), ``config`` being a YAML
path or a ``RunConfig``.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from gymnasium.envs.registration import register as _register_env
from gymnasium.envs.registration import registry as _env_registry

from rein2_tiers.config import RunConfig, load_config, parse_config
from rein2_tiers.errors import (
    AgentFileError,
    CheckpointError,
    ConfigError,
    EvaluationError,
    Rein2Error,
    RunDirError,
    UnknownNameError,
)
from rein2_tiers.registry import register

if TYPE_CHECKING:
    from rein2_tiers.envs.factory import FactoryEnv
    from rein2_tiers.envs.outer import OuterEnv
    from rein2_tiers.envs.outer_vec import OuterVecEnv
    from rein2_tiers.evaluation import Backend, EvalJob, EvalResult, make_backend
    from rein2_tiers.hierarchy import build_graph
    from rein2_tiers.learners import MLPSpec, SB3Learner
    from rein2_tiers.run import evaluate_prepared, train
    from rein2_tiers.training.export import NodeResult, RunResult
    from rein2_tiers.wiring import System, build_system, env, parallel_env

__version__ = "0.1.0"

if "Rein2Outer-v0" not in _env_registry:
    _register_env(
        id="Rein2Outer-v0", entry_point="rein2_tiers.wiring:make_outer_env", disable_env_checker=True
    )
if "CartPoleFamily-v0" not in _env_registry:  # = inner.family.CARTPOLE_FAMILY_ID; CartPole-v1's limits
    _register_env(
        id="CartPoleFamily-v0",
        entry_point="rein2_tiers.inner.family:CartPoleFamilyEnv",
        max_episode_steps=500,
        reward_threshold=475.0,
    )

if "AcrobotFamily-v0" not in _env_registry:  # = inner.acrobot_family.ACROBOT_FAMILY_ID; Acrobot-v1's limits
    _register_env(
        id="AcrobotFamily-v0",
        entry_point="rein2_tiers.inner.acrobot_family:AcrobotFamilyEnv",
        max_episode_steps=500,
        reward_threshold=-100.0,
    )

if "MountainCarFamily-v0" not in _env_registry:  # = inner.mountaincar_family.MOUNTAINCAR_FAMILY_ID
    _register_env(  # MountainCar-v0's limits
        id="MountainCarFamily-v0",
        entry_point="rein2_tiers.inner.mountaincar_family:MountainCarFamilyEnv",
        max_episode_steps=200,
        reward_threshold=-110.0,
    )

# Public name -> the module that defines it, imported on first access (PEP 562).
_LAZY = {
    "Backend": "rein2_tiers.evaluation",
    "EvalJob": "rein2_tiers.evaluation",
    "EvalResult": "rein2_tiers.evaluation",
    "make_backend": "rein2_tiers.evaluation",
    "FactoryEnv": "rein2_tiers.envs.factory",
    "OuterEnv": "rein2_tiers.envs.outer",
    "OuterVecEnv": "rein2_tiers.envs.outer_vec",
    "build_graph": "rein2_tiers.hierarchy",
    "MLPSpec": "rein2_tiers.learners.forward",
    "SB3Learner": "rein2_tiers.learners.sb3",
    "evaluate_prepared": "rein2_tiers.run",
    "train": "rein2_tiers.run",
    "NodeResult": "rein2_tiers.training.export",
    "RunResult": "rein2_tiers.training.export",
    "GenerateResult": "rein2_tiers.transfer.generate",
    "generate": "rein2_tiers.transfer.generate",
    "System": "rein2_tiers.wiring",
    "build_system": "rein2_tiers.wiring",
    "env": "rein2_tiers.wiring",
    "parallel_env": "rein2_tiers.wiring",
}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'rein2_tiers' has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "AgentFileError",
    "Backend",
    "CheckpointError",
    "ConfigError",
    "EvalJob",
    "EvalResult",
    "EvaluationError",
    "FactoryEnv",
    "GenerateResult",
    "MLPSpec",
    "NodeResult",
    "OuterEnv",
    "OuterVecEnv",
    "Rein2Error",
    "RunConfig",
    "RunDirError",
    "RunResult",
    "SB3Learner",
    "System",
    "UnknownNameError",
    "build_graph",
    "build_system",
    "env",
    "evaluate_prepared",
    "generate",
    "load_config",
    "make_backend",
    "parallel_env",
    "parse_config",
    "register",
    "train",
]
