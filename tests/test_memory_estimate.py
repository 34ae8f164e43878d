"""The run's memory is estimated from the config before anything is built, and refused above a limit.

The estimate's counts are those of the models SB3 builds (acting weights and every parameter, for
each algorithm family and ``net_arch`` form); configs whose product of sizes would fill the memory
(a chain of meta-learners, a ``full`` strategy over a wide leaf) are one line under an address-space
limit, so a regression fails with a MemoryError instead of eating the machine's RAM.
"""

from __future__ import annotations

import copy
import json
import os
import resource
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import ROOT, tiny_dict
from test_memory_bounds import ADDRESS_SPACE, RUNNER

from rein2_tiers.config import parse_config
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.hierarchy import build_graph, is_leaf, tiers
from rein2_tiers.memory import Sizes, _env_sizes, _model, _outer_sizes, estimate_memory
from rein2_tiers.wiring import build_system

META = [
    ("ppo", {}, [16]),
    ("a2c", {}, None),
    ("a2c", {"policy_kwargs": {"net_arch": {"pi": [8], "vf": [12]}}}, None),
    ("sac", {"buffer_size": 50}, None),
    (
        "sac",
        {"buffer_size": 50, "policy_kwargs": {"net_arch": {"pi": [8], "qf": [12]}, "n_critics": 3}},
        None,
    ),
    ("td3", {"buffer_size": 50}, [16]),
    ("ddpg", {"buffer_size": 50}, None),
]


@pytest.mark.parametrize(("algo", "kwargs", "arch"), META)
def test_the_estimate_counts_what_sb3_builds(
    algo: str, kwargs: dict[str, Any], arch: list[int] | None
) -> None:
    data = tiny_dict()
    data["hierarchy"]["nodes"][0]["learner"] = {"algo": algo, "kwargs": kwargs, "net_arch": arch}
    cfg = parse_config(data)
    graph = build_graph(cfg)
    system = build_system(cfg, SerialBackend())
    sizes: dict[str, Sizes] = {}
    for level in tiers(graph):
        for node in level:
            node_cfg = graph.nodes[node]["config"]
            if is_leaf(graph, node):
                obs, act, _, _ = _env_sizes(node_cfg.env, "")
            else:
                obs, act, _, _ = _outer_sizes(graph, node, sizes)
            acting, total, _ = _model(node_cfg.learner, obs, act)
            sizes[node] = Sizes(obs, act, acting)
            learner = system.learners[node]
            assert acting == learner.n_weights, node
            assert total == sum(p.numel() for p in learner.model.policy.parameters()), node
    assert (
        sum(size for _, size in estimate_memory(cfg, graph)) < 1e8
    )  # a tiny run (SAC's default [256, 256] included)


def _chain(tiers_: int) -> dict[str, Any]:
    """``tiers_`` PPO meta-learners in a chain over one DQN leaf, each writing 5 % of its child."""
    data = tiny_dict()
    meta, leaf = data["hierarchy"]["nodes"]
    nodes = [{**copy.deepcopy(meta), "id": f"m{i}"} for i in range(tiers_)] + [leaf]
    edges = [
        {"parent": f"m{i}", "child": nodes[i + 1]["id"], "strategy": {"name": "random", "fraction": 0.05}}
        for i in range(tiers_)
    ]
    data["hierarchy"] = {"nodes": nodes, "edges": edges}
    return data


def _write(folder: Path, name: str, data: dict[str, Any]) -> str:
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def test_runs_above_the_memory_limit_are_refused_before_anything_is_allocated(tmp_path: Path) -> None:
    wide = tiny_dict()
    wide["hierarchy"]["nodes"][1]["learner"]["net_arch"] = [4096, 4096]
    wide["hierarchy"]["edges"][0]["strategy"] = {"name": "full"}
    low = tiny_dict()
    low["train"]["memory_limit_gb"] = 1e-6
    limit = "train.memory_limit_gb: the run needs about"
    out = str(tmp_path / "o")
    cases = {
        "a chain of 30 PPO nodes at 5 %": (["validate", _write(tmp_path, "chain", _chain(30))], limit),
        "a [4096, 4096] leaf, strategy full": (
            ["train", _write(tmp_path, "wide", wide), "--out", out],
            limit,
        ),
        "a tiny run under a lowered limit": (
            ["train", _write(tmp_path, "low", low), "--out", out],
            "above the limit of 1e-06 GB (largest part: hierarchy.nodes[0] (meta) PPO parameters",
        ),
    }

    def address_limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))

    proc = subprocess.run(
        [sys.executable, "-c", RUNNER, json.dumps({k: v[0] for k, v in cases.items()})],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        preexec_fn=address_limit,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    results = json.loads(proc.stdout.strip().splitlines()[-1])
    for name, (_, expect) in cases.items():
        code, err = results[name]
        assert code == 2 and len(err.strip().splitlines()) == 1 and expect in err, (name, err)
    assert not (tmp_path / "o").exists()


def test_the_memory_limit_may_be_raised_on_resume() -> None:
    """A machine's limit is no part of the run: changing it keeps the checkpoint valid."""
    from rein2_tiers.resume import config_fingerprint

    cfg = parse_config(tiny_dict())
    raised = cfg.model_copy(update={"train": cfg.train.model_copy(update={"memory_limit_gb": 64.0})})
    assert config_fingerprint(raised) == config_fingerprint(cfg)
