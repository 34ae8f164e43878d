"""Top-level meta-steps per second of the bundled factory: batched rollouts against the reference.

``benchmarks/factory_throughput.py`` is the command (``--quick``: fewer steps, no lockstep row).

``configs/three_tier_factory_fixed.yaml`` is the bundled factory with frozen middle nodes: the top
is the only learner, and each top meta-step scores every middle node by rolling out its outer env
for its whole horizon (3 x 16 middle meta-steps, ~114k inner-env steps with untrained networks).
Both paths run in this one process on the same seeds and actions:

* batched (``evaluation.batch_rollouts: true``, the default): every rollout step of every middle
  node of a top step in one backend call (``observation: difference``: the actions need no
  score, so they are all computed first);
* reference (``batch_rollouts: false``): ``MetaChild.rollout``, one backend call per middle step;
* lockstep (full mode): the middles observing ``state`` (which holds their last scores), so
  only step t of all middle rollouts can share a call: 16 calls per top step.

Measured twice: the top's ``OuterEnv.step`` alone (interleaved rounds, each path's outputs
checked equal), and ``train()`` end to end (PPO updates, checkpoint, export; the two runs' CSV
rows checked equal). ``configs/three_tier_factory.yaml`` (trainable middles: the factory steps
each middle once per factory step, no rollouts) is timed end to end for reference. numpy and
torch run single-threaded. Target: batched >= 3x the reference in top meta-steps per second.
"""

from __future__ import annotations

import csv
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from rein2_tiers.config import RunConfig, load_config, parse_config
from rein2_tiers.evaluation.base import EvalJob, EvalResult
from rein2_tiers.evaluation.vector import VectorBackend
from rein2_tiers.run import train
from rein2_tiers.wiring import build_system

FIXED = Path("configs/three_tier_factory_fixed.yaml")  # a checkout's, relative to the working directory
TRAINABLE = Path("configs/three_tier_factory.yaml")


class CountingBackend(VectorBackend):
    """The vector backend, counting its ``evaluate`` calls."""

    def __init__(self) -> None:
        super().__init__()
        self.calls = 0

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        self.calls += 1
        return super().evaluate(jobs)


def config(path: Path, batch: bool, observation: str | None = None, meta_steps: int = 16) -> RunConfig:
    """``path`` with ``batch_rollouts`` set (and the middles' observation), sized for a benchmark."""
    data = load_config(path).model_dump(mode="json")
    data["evaluation"].update(batch_rollouts=batch, final_episodes=10)
    data["train"].update(
        meta_steps=meta_steps, checkpoint_every=meta_steps, log_formats=["csv"], progress_bar=False
    )
    if observation is not None:
        for node in data["hierarchy"]["nodes"]:
            if node["id"] != "top" and "outer" in node and node.get("env") is None:
                node["outer"]["observation"] = observation
    return parse_config(data)


@dataclass
class Measured:
    """One path's running totals."""

    label: str
    cfg: RunConfig
    seconds: float = 0.0
    steps: int = 0
    inner: int = 0
    calls: int = 0
    rounds: list[tuple[float, int, int]] = field(default_factory=list)  # (seconds, steps, inner steps)
    outputs: list[tuple[float, int, dict[str, float]]] = field(default_factory=list)

    @property
    def rate(self) -> float:
        """Top meta-steps/s of the fastest round: other jobs share the cores, and only ever slow one down."""
        return max(steps / seconds for seconds, steps, _ in self.rounds)

    def row(self) -> dict[str, float]:
        return {
            "top_steps_per_s": self.rate,
            "top_steps_per_s_overall": self.steps / self.seconds,
            "inner_steps_per_s": max(inner / seconds for seconds, _, inner in self.rounds),
            "calls_per_top_step": self.calls / self.steps,
            "inner_steps_per_top_step": self.inner / self.steps,
        }


def env_rates(paths: list[Measured], rounds: int, steps: int) -> None:
    """The top's ``OuterEnv.step``: ``rounds`` rounds of ``steps`` steps per path, order alternating."""
    live = []
    for p in paths:
        backend = CountingBackend()
        top = build_system(p.cfg, backend).outer_envs["top"]
        top.reset(seed=0)
        top.step(np.zeros(top.action_space.shape, np.float32))  # warm the backend's caches
        live.append((p, top, backend))
    rng = np.random.default_rng(0)
    for r in range(rounds):
        actions = [rng.uniform(-1, 1, live[0][1].action_space.shape).astype(np.float32) for _ in range(steps)]
        for p, top, backend in live if r % 2 == 0 else live[::-1]:
            calls, inner = backend.calls, 0
            start = time.perf_counter()
            for action in actions:
                _, reward, _, _, info = top.step(action)
                p.outputs.append((reward, info["inner_steps"], info["scores"]))
                inner += info["inner_steps"]
            seconds = time.perf_counter() - start
            p.rounds.append((seconds, steps, inner))
            p.seconds, p.steps, p.inner = p.seconds + seconds, p.steps + steps, p.inner + inner
            p.calls += backend.calls - calls
    for p in paths[1:]:
        if p.outputs != paths[0].outputs:
            raise AssertionError(f"{p.label} differs from {paths[0].label}")


def rows_of(run_dir: Path) -> list[dict[str, str]]:
    with open(run_dir / "meta_steps" / "progress.csv", newline="") as f:
        return [{k: v for k, v in r.items() if not k.startswith("time")} for r in csv.DictReader(f)]


def end_to_end(cfgs: dict[str, RunConfig]) -> tuple[dict[str, dict[str, float]], bool]:
    """``train()`` meta-steps/s of each config; whether the fixed-factory runs logged equal rows."""
    out, rows = {}, {}
    for label, cfg in cfgs.items():
        with tempfile.TemporaryDirectory() as run_dir:
            result = train(cfg, out_dir=run_dir)
            rows[label] = rows_of(result.run_dir)
        out[label] = {
            "meta_steps_per_s": result.meta_steps / result.wall_time,
            "inner_steps_per_s": result.inner_steps / result.wall_time,
            "meta_steps": result.meta_steps,
        }
        print(f"  train() {label}: {out[label]['meta_steps_per_s']:.2f} meta-steps/s", file=sys.stderr)
    return out, rows["fixed, batched"] == rows["fixed, reference"]


def measure(quick: bool = False) -> tuple[str, dict[str, Any]]:
    """Both paths (``quick``: fewer steps, no lockstep row): the report and its numbers."""
    torch.set_num_threads(1)
    start = time.perf_counter()
    rounds, steps, e2e_steps, factory_steps = (2, 2, 4, 16) if quick else (4, 3, 16, 64)
    paths = [Measured("batched", config(FIXED, True)), Measured("reference", config(FIXED, False))]
    env_rates(paths, rounds, steps)
    lockstep: list[Measured] = []
    if not quick:
        lockstep = [
            Measured("lockstep (state)", config(FIXED, True, "state")),
            Measured("reference (state)", config(FIXED, False, "state")),
        ]
        env_rates(lockstep, rounds // 2, steps)
    e2e, equal = end_to_end(
        {
            "fixed, batched": config(FIXED, True, meta_steps=e2e_steps),
            "fixed, reference": config(FIXED, False, meta_steps=e2e_steps),
            "three_tier_factory (trainable middles)": config(TRAINABLE, True, meta_steps=factory_steps),
        }
    )
    total = time.perf_counter() - start
    data: dict[str, Any] = {p.label: p.row() for p in paths + lockstep}
    return report(paths, lockstep, e2e, equal, total), {"env": data, "end_to_end": e2e, "total_s": total}


def report(
    paths: list[Measured],
    lockstep: list[Measured],
    e2e: dict[str, dict[str, float]],
    equal: bool,
    total: float,
) -> str:
    out = [
        "## three_tier_factory_fixed: the top's OuterEnv.step (identical outputs checked)",
        "",
        "| path | top meta-steps/s | (all rounds) | inner steps/s | backend calls / top step "
        "| inner steps / top step |",
        "|---|---|---|---|---|---|",
    ]
    for p in paths + lockstep:
        r = p.row()
        out.append(
            f"| {p.label} | {r['top_steps_per_s']:.2f} | {r['top_steps_per_s_overall']:.2f} | "
            f"{r['inner_steps_per_s'] / 1e3:,.0f}k | "
            f"{r['calls_per_top_step']:.0f} | {r['inner_steps_per_top_step']:,.0f} |"
        )
    ratio = paths[0].rate / paths[1].rate
    out += [
        "",
        "top meta-steps/s and inner steps/s: the fastest of the interleaved rounds; (all rounds): total",
        "",
        f"batched / reference: {ratio:.2f}x",
    ]
    if lockstep:
        out.append(f"lockstep / reference (observation: state): {lockstep[0].rate / lockstep[1].rate:.2f}x")
    out += [
        "",
        "## train() end to end",
        "",
        "| run | meta-steps | meta-steps/s | inner steps/s |",
        "|---|---|---|---|",
    ]
    out += [
        f"| {label} | {r['meta_steps']:.0f} | {r['meta_steps_per_s']:.2f} | "
        f"{r['inner_steps_per_s'] / 1e3:,.0f}k |"
        for label, r in e2e.items()
    ]
    e2e_ratio = e2e["fixed, batched"]["meta_steps_per_s"] / e2e["fixed, reference"]["meta_steps_per_s"]
    out += [
        "",
        f"fixed batched / reference: {e2e_ratio:.2f}x; CSV rows identical: {'yes' if equal else 'NO'}",
        "",
        f"- {'met' if ratio >= 3 else 'MISSED'}: batched >= 3x reference top meta-steps/s "
        f"({ratio:.2f}x env, {e2e_ratio:.2f}x train())",
        f"- total {total / 60:.1f} min",
    ]
    return "\n".join(out)
