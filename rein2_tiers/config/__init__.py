"""Typed run configuration: YAML in, validated frozen objects out."""

from rein2_tiers.config.load import load_config, parse_config
from rein2_tiers.config.schema import (
    EdgeConfig,
    EnvConfig,
    EvaluationConfig,
    HierarchyConfig,
    LearnerConfig,
    NodeConfig,
    OuterConfig,
    ReferenceScores,
    RunConfig,
    StrategyConfig,
    TrainConfig,
)

__all__ = [
    "EdgeConfig",
    "EnvConfig",
    "EvaluationConfig",
    "HierarchyConfig",
    "LearnerConfig",
    "NodeConfig",
    "OuterConfig",
    "ReferenceScores",
    "RunConfig",
    "StrategyConfig",
    "TrainConfig",
    "load_config",
    "parse_config",
]
