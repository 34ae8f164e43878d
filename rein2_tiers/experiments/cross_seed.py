"""Cross-seed transfer: does a top's action name the same agent when the leaf is built from another seed?

A top (the meta-learner of a two-tier config) is trained with seed A, as ``rein2 train`` trains it;
its deterministic action then generates an agent for leaves built with seed A and with seeds B
(other initial networks, other RBV subsets), each scored on 100 fresh episodes.
With the linear leaf written whole in absolute mode the agent is the same on every seed; with the
paper's formulation (a random 1 % of a [64, 64] net, offsets) the same action is a different agent.
The study function ``cross-seed`` (``benchmarks/studies/transfer_cross_seed.yaml``).
"""

from __future__ import annotations

import csv
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field

from rein2_tiers.config import load_config
from rein2_tiers.evaluation import make_backend
from rein2_tiers.evaluation.greedy import CONFIRM_EPISODES, CONFIRM_SEEDS
from rein2_tiers.run import train
from rein2_tiers.transfer.build import TransferConfig, generate_zero_shot, leaf_of, run_config, score


class CrossSeedArgs(BaseModel):
    """A two-tier run config (its meta-learner is the top), the seeds, the top's training length."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    config: Path
    train_seeds: list[int] = Field(default=[0, 1, 2], min_length=1)
    test_seeds: list[int] = Field(default=[10, 11, 12, 13, 14, 15], min_length=1)
    meta_steps: int = Field(default=600, gt=0)
    out: Path = Path("rein2_results/cross_seed")


def run_cross_seed(args: CrossSeedArgs) -> None:
    """One JSON per training seed under ``out`` (finished ones are printed, not rerun)."""
    torch.set_num_threads(1)
    run_cfg = load_config(args.config)
    cfg = TransferConfig(run=run_cfg, context="zeros", members=[{}])
    backend = make_backend("vector")
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    for a in args.train_seeds:
        path = out / f"{run_cfg.name}_train{a}.json"
        if path.exists():
            print(path.read_text())
            continue
        start = time.time()
        with tempfile.TemporaryDirectory() as runs:  # rein2 train's run of the config with seed A
            run = train(run_config(cfg, a, args.meta_steps), out_dir=runs)
            with (run.run_dir / "meta_steps" / "progress.csv").open() as f:
                last = list(csv.DictReader(f))[-1]
        model = run.models[next(n.id for n in run_cfg.hierarchy.nodes if n.env is None)]
        rows: dict[str, float] = {}
        for b in [a, *args.test_seeds]:
            weights, _, env = generate_zero_shot(cfg, model, {}, b, backend)
            rng = np.random.default_rng([a, b, 0xC5])
            mean, _ = score(backend, leaf_of(env), weights, rng.integers(*CONFIRM_SEEDS, CONFIRM_EPISODES))
            rows[str(b)] = mean
        result = {
            "config": str(args.config),
            "train_seed": a,
            "meta_steps": args.meta_steps,
            "pretrain_inner_steps": run.inner_steps,
            "last_generated_mean": float(last[f"{leaf_of(env).node}/score"]),
            "score_100_by_leaf_seed": rows,
            "same_seed": rows[str(a)],
            "other_seeds_mean": float(np.mean([rows[str(b)] for b in args.test_seeds])),
            "seconds": time.time() - start,
        }
        path.write_text(json.dumps(result, indent=1))
        print(json.dumps(result))
    backend.close()
