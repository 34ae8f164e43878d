"""Entry point of the gymnasium registration: ``gymnasium.make("rein2_tiers:Rein2Outer-v0", config=...)``."""

from __future__ import annotations

from pathlib import Path

from rein2_tiers.config import RunConfig, load_config
from rein2_tiers.envs.outer import OuterEnv
from rein2_tiers.evaluation import Backend
from rein2_tiers.hierarchy import roots


def make_outer_env(
    config: RunConfig | str | Path, node: str | None = None, backend: Backend | None = None
) -> OuterEnv:
    """The outer env of ``node`` (default: the first root) of the hierarchy in ``config``."""
    from rein2_tiers.system import build_system

    cfg = config if isinstance(config, RunConfig) else load_config(config)
    system = build_system(cfg, backend)
    node = node or roots(system.graph)[0]
    if node not in system.outer_envs:
        raise KeyError(f"node {node!r} is not a meta-learner of this hierarchy")
    return system.outer_envs[node]
