"""Small factories for the factory tests: [16] nets, the serial backend, one episode per agent."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test
from pettingzoo.utils.conversions import parallel_to_aec

from rein2_tiers.config import RunConfig, parse_config
from rein2_tiers.envs.factory import FactoryEnv
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.wiring import build_system

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
BUNDLED = sorted(CONFIGS.glob("*.yaml"))


def shrink(cfg: RunConfig, episodes: int = 1) -> RunConfig:
    """The same hierarchy with [16] nets, ``episodes`` greedy episodes and the serial backend."""
    nodes = [
        n.model_copy(update={"learner": n.learner.model_copy(update={"net_arch": [16]})})
        for n in cfg.hierarchy.nodes
    ]
    evaluation = cfg.evaluation.model_copy(
        update={
            "backend": "serial",
            "episodes": episodes,
            "recheck_episodes": episodes,
            "final_episodes": episodes,
        }
    )
    return cfg.model_copy(
        update={"hierarchy": cfg.hierarchy.model_copy(update={"nodes": nodes}), "evaluation": evaluation}
    )


def factory_of(cfg: RunConfig, live: bool = False) -> FactoryEnv:
    return build_system(cfg, SerialBackend(), live_children=live).factory()


def sampled_actions(env: FactoryEnv, rng: np.random.Generator) -> dict[str, np.ndarray]:
    return {a: rng.uniform(-1, 1, env.action_space(a).shape).astype(np.float32) for a in env.agents}


def node(id_: str, algo: str, env: str | None = None, **extra: Any) -> dict[str, Any]:
    kwargs = {
        "sac": {"buffer_size": 64, "learning_starts": 2, "batch_size": 4},
        "td3": {"buffer_size": 64, "learning_starts": 2, "batch_size": 4},
        "ppo": {"n_steps": 4, "batch_size": 4, "n_epochs": 1},
        "a2c": {"n_steps": 4},
    }.get(algo, {})
    out: dict[str, Any] = {"id": id_, "learner": {"algo": algo, "net_arch": [16], "kwargs": kwargs}, **extra}
    if env is not None:
        out["env"] = env
    return out


def mixed_cfg() -> RunConfig:
    """Four tiers, two roots, a leaf beside meta children, SAC and (frozen) TD3 middle nodes."""
    return parse_config(
        {
            "name": "mixed",
            "hierarchy": {
                "nodes": [
                    node("r1", "ppo", outer={"horizon": 3}),
                    node("m_sac", "sac"),
                    node("m_td3", "td3", trainable=False),
                    node("deep", "a2c"),
                    node("r2", "a2c", outer={"horizon": 5}),
                    *(node(f"l{i}", "dqn", "CartPole-v1") for i in range(1, 6)),
                ],
                "edges": [
                    {"parent": "r1", "child": "m_sac", "strategy": {"size": 3}},
                    {"parent": "r1", "child": "m_td3", "strategy": {"size": 3}},
                    {"parent": "r1", "child": "l1"},
                    {"parent": "m_sac", "child": "deep", "strategy": {"size": 3}},
                    {"parent": "deep", "child": "l2"},
                    {"parent": "m_sac", "child": "l3"},
                    {"parent": "m_td3", "child": "l4"},
                    {"parent": "r2", "child": "l5"},
                ],
            },
            "evaluation": {"backend": "serial", "episodes": 1, "recheck_episodes": 1, "final_episodes": 1},
            "train": {
                "meta_steps": 16,
                "block_steps": 4,
                "checkpoint_every": 16,
                "log_formats": ["csv"],
                "progress_bar": False,
            },
        }
    )


def pettingzoo_checks(make: Callable[[], FactoryEnv], num_cycles: int = 3) -> None:
    """PettingZoo's own checkers; their style warnings (agent names, zero first obs) are not failures."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        parallel_api_test(make(), num_cycles=num_cycles)
        parallel_seed_test(make, num_cycles=num_cycles)
        api_test(parallel_to_aec(make()), num_cycles=num_cycles)
