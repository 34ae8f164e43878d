"""Batched rollouts of meta-learner children equal the one-call-per-step reference, bit for bit.

A parent whose meta children are not agents (``trainable: false`` under the only learning node)
scores each child by rolling out its outer env. ``evaluation.batch_rollouts`` pools those
rollouts' evaluations (``envs/plans.py``); these tests run real SB3 models on real envs both
ways and compare everything a step returns, every outer env's state afterwards, the backend
calls it took, and the CSV rows of a whole ``train()`` run.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from conftest import CONFIGS, CountingBackend, meta_rows

from rein2_tiers.config import RunConfig, parse_config
from rein2_tiers.evaluation.vector import VectorBackend
from rein2_tiers.resume import config_fingerprint
from rein2_tiers.run import train
from rein2_tiers.wiring import System, build_system

MIDDLES = ("mid_ppo", "mid_a2c", "mid_frozen")


def fixed_three_tier(observation: str, batch: bool) -> RunConfig:
    """tiny_three_tier.yaml with every middle node frozen: the top rolls each one out per step."""
    data = yaml.safe_load((CONFIGS / "tiny_three_tier.yaml").read_text())
    for node in data["hierarchy"]["nodes"]:
        if node["id"] in MIDDLES:
            node["trainable"] = False
            node["outer"]["observation"] = observation
    data["evaluation"].update(backend="vector", batch_rollouts=batch)
    return parse_config(data)


def four_tier(batch: bool) -> RunConfig:
    """top -> mid -> sub -> leaf (+ a leaf under mid and one under top): rollouts inside rollouts."""

    def meta(node: str, horizon: int, observation: str, trainable: bool = False) -> dict[str, Any]:
        learner = {"algo": "ppo", "net_arch": [16], "kwargs": {"n_steps": 4, "batch_size": 4, "n_epochs": 1}}
        out: dict[str, Any] = {"id": node, "learner": learner, "outer": {"horizon": horizon}}
        out["outer"]["observation"] = observation
        if not trainable:
            out["trainable"] = False
        return out

    def leaf(node: str, env: str) -> dict[str, Any]:
        return {"id": node, "learner": {"algo": "dqn", "net_arch": [16]}, "env": env}

    edge = {"strategy": {"name": "random", "size": 3}}
    return parse_config(
        {
            "name": "four_tier",
            "hierarchy": {
                "nodes": [
                    meta("top", 4, "difference", trainable=True),
                    meta("mid", 3, "difference"),
                    meta("sub", 2, "zeros"),
                    leaf("cart", "CartPole-v1"),
                    leaf("car", "MountainCar-v0"),
                    leaf("acro", "Acrobot-v1"),
                ],
                "edges": [
                    {"parent": "top", "child": "mid", **edge},
                    {"parent": "top", "child": "acro", **edge},
                    {"parent": "mid", "child": "sub", **edge},
                    {"parent": "mid", "child": "car", **edge},
                    {"parent": "sub", "child": "cart", **edge},
                ],
            },
            "evaluation": {"backend": "vector", "episodes": 2, "batch_rollouts": batch},
        }
    )


def assert_same(a: Any, b: Any, where: str = "") -> None:
    """Deep equality of plain data and numpy arrays, exact (bit for bit)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for key in a:
            assert_same(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=where)
        assert a.dtype == np.asarray(b).dtype, where
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{where}[{i}]")
    else:
        assert a == b and type(a) is type(b), f"{where}: {a!r} != {b!r}"


def run_top(cfg: RunConfig, steps: int) -> tuple[System, CountingBackend, list[tuple[Any, ...]]]:
    """``steps`` top meta-steps from seed 3 with fixed random actions; every step's output."""
    backend = CountingBackend(VectorBackend())
    system = build_system(cfg, backend, live_children=True)
    top = system.outer_envs["top"]
    top.reset(seed=3)
    rng = np.random.default_rng(0)
    out = [top.step(rng.uniform(-1, 1, top.action_space.shape).astype(np.float32)) for _ in range(steps)]
    return system, backend, out


def compare(batched: RunConfig, reference: RunConfig, steps: int) -> tuple[list[int], list[int]]:
    """Both runs step for step and state for state; returns each one's backend calls (jobs per call)."""
    fast, fast_backend, fast_out = run_top(batched, steps)
    slow, slow_backend, slow_out = run_top(reference, steps)
    assert fast.outer_envs["top"].batch_rollouts and not slow.outer_envs["top"].batch_rollouts
    assert_same(fast_out, slow_out, "steps")
    assert all(info["inner_steps"] > 0 for *_, info in fast_out)
    for node, env in fast.outer_envs.items():
        assert_same(env.get_state(), slow.outer_envs[node].get_state(), node)
    for node, learner in fast.learners.items():
        np.testing.assert_array_equal(learner.get_flat(), slow.learners[node].get_flat())
    assert sum(fast_backend.calls) == sum(slow_backend.calls)  # the same jobs, fewer calls
    return fast_backend.calls, slow_backend.calls


@pytest.mark.parametrize("observation", ["zeros", "difference", "state"])
def test_three_tier_rollouts_batched_equal_unbatched(observation: str) -> None:
    steps = 3
    fast, slow = compare(fixed_three_tier(observation, True), fixed_three_tier(observation, False), steps)
    horizon = 4  # every middle node's outer.horizon in tiny_three_tier.yaml
    # the reference: an (empty) call for the top's own leaves, then one per step of each middle rollout
    assert len([c for c in slow if c]) == steps * len(MIDDLES) * horizon
    # batched: scores-blind observations send every rollout step at once; state goes in lockstep
    assert len(fast) == steps * (1 if observation != "state" else horizon)
    assert all(c == len(MIDDLES) * (horizon if observation != "state" else 1) for c in fast)


def test_rollouts_inside_rollouts_batched_equal_unbatched() -> None:
    fast, slow = compare(four_tier(True), four_tier(False), steps=2)
    # per top step: mid's 3 steps in lockstep, each holding sub's whole 2-step rollout (+ the top's
    # own acrobot leaf in the first call) against 1 + 3 x (1 + 2) calls one at a time
    assert fast == [1 + 1 + 2, 1 + 2, 1 + 2] * 2
    assert len(slow) == 2 * (1 + 3 * (1 + 2))


def test_train_csv_rows_batched_equal_unbatched(tmp_path: Path) -> None:
    rows = {}
    for batch in (True, False):
        result = train(fixed_three_tier("difference", batch), out_dir=tmp_path / str(batch))
        rows[batch] = [
            {k: v for k, v in r.items() if not k.startswith("time")} for r in meta_rows(result.run_dir)
        ]
        assert rows[batch]
    assert rows[True] == rows[False]


def test_a_checkpoint_resumes_with_either_path() -> None:
    """The flag changes no result, so it is not part of what a checkpoint must match."""
    assert config_fingerprint(fixed_three_tier("zeros", True)) == config_fingerprint(
        fixed_three_tier("zeros", False)
    )
