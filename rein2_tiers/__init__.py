"""rein2_tiers: RL agents that give birth to prepared RL agents (REIN-2 and its factory).

Importing the package registers ``Rein2Outer-v0`` with gymnasium, so
``gymnasium.make("rein2_tiers:Rein2Outer-v0", config="configs/cartpole_ppo_dqn.yaml")``
builds the outer environment of a config's top meta-learner.
"""

from gymnasium.envs.registration import register as _register_env
from gymnasium.envs.registration import registry as _env_registry

from rein2_tiers.config import RunConfig, load_config, parse_config
from rein2_tiers.envs.factory import FactoryEnv
from rein2_tiers.envs.outer import OuterEnv
from rein2_tiers.envs.outer_vec import OuterVecEnv
from rein2_tiers.errors import (
    AgentFileError,
    CheckpointError,
    ConfigError,
    EvaluationError,
    Rein2Error,
    RunDirError,
    UnknownNameError,
)
from rein2_tiers.evaluation import Backend, EvalJob, EvalResult, make_backend
from rein2_tiers.hierarchy import build_graph
from rein2_tiers.learners import MLPSpec, SB3Learner
from rein2_tiers.registry import register
from rein2_tiers.run import evaluate_prepared, train
from rein2_tiers.system import System, build_system
from rein2_tiers.training.export import RunResult

__version__ = "0.1.0"

if "Rein2Outer-v0" not in _env_registry:
    _register_env(
        id="Rein2Outer-v0", entry_point="rein2_tiers.envs.make:make_outer_env", disable_env_checker=True
    )

__all__ = [
    "AgentFileError",
    "Backend",
    "CheckpointError",
    "ConfigError",
    "EvalJob",
    "EvalResult",
    "EvaluationError",
    "FactoryEnv",
    "MLPSpec",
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
    "evaluate_prepared",
    "load_config",
    "make_backend",
    "parse_config",
    "register",
    "train",
]
