"""Train a conditioned top on a family's training members; score it zero-shot on every member.

Per seed S: the top (``configs/transfer/factory_conditioned_<context>.yaml``, optionally varied with
``top_arch`` / ``log_std`` / ``lr_k``) trains ``meta_steps`` meta-steps (summed over the training
members) with seed S, as ``rein2 train`` trains it (``rein2_tiers.run.train``); then, for each
member (held-out and training), its deterministic action on
that member's context generates one agent for a leaf built with ANOTHER seed (S + 1000:
cross-seed), scored on 100 fresh episodes. The family (its members, its solve threshold) is the
template leaf's env's (``rein2_tiers.inner.families``: CartPoleFamily-v0, AcrobotFamily-v0,
MountainCarFamily-v0).
Results, per trial, under ``out/<variant>/``: ``seed<S>.json`` (scores, pre-training inner steps,
seconds), ``seed<S>.csv`` (the training curve: the run's ``meta_steps/progress.csv``: meta-steps,
inner steps, the generated agents' mean score) and ``models/seed<S>.zip`` (the top, for the
``transfer-race`` and ``transfer-adapt`` study functions). A finished trial is skipped. The study function
``transfer-tops`` (``benchmarks/studies/transfer_*_tops.yaml``, ``transfer_*tune*.yaml``).
"""

from __future__ import annotations

import csv
import json
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field

from rein2_tiers.evaluation import make_backend
from rein2_tiers.evaluation.greedy import CONFIRM_EPISODES, CONFIRM_SEEDS
from rein2_tiers.run import train
from rein2_tiers.transfer.build import (
    TransferConfig,
    family,
    generate_zero_shot,
    leaf_of,
    load_transfer,
    run_config,
    score,
)

CROSS_SEED = 1000


def varied(
    cfg: TransferConfig, arch: str | None, log_std: float | None, lr_k: float | None
) -> TransferConfig:
    """The config with the top's net, initial exploration or learning rate changed."""
    data = cfg.model_dump()
    meta = next(n for n in data["run"]["hierarchy"]["nodes"] if n["env"] is None)
    if arch is not None:
        meta["learner"]["net_arch"] = [int(x) for x in arch.split(",") if x]
    if log_std is not None:
        meta["learner"]["kwargs"].setdefault("policy_kwargs", {})["log_std_init"] = log_std
    if lr_k is not None:
        meta["learner"]["learning_rate_times_k"] = lr_k
    return TransferConfig.model_validate(data)


def zero_shot(cfg: TransferConfig, model: Any, seed: int, backend: Any) -> dict[str, dict[str, Any]]:
    """Every member's zero-shot agent (leaf seed ``seed + CROSS_SEED``) on 100 fresh episodes."""
    out: dict[str, dict[str, Any]] = {}
    fam = family(cfg)
    groups = {"held_out": fam.heldout(), "training": fam.training()}
    for group, members in groups.items():
        for name, kwargs in members.items():
            weights, cost, env = generate_zero_shot(cfg, model, kwargs, seed + CROSS_SEED, backend)
            rng = np.random.default_rng([seed, 0x25, len(out)])
            mean, _ = score(backend, leaf_of(env), weights, rng.integers(*CONFIRM_SEEDS, CONFIRM_EPISODES))
            out[name] = {"group": group, "score": mean, "probe_steps": cost}
            if fam.signs is not None:
                out[name]["signs"] = fam.signs(kwargs)
    return out


class TopsArgs(BaseModel):
    """A transfer config, its seeds and training length, optional variations, the results folder."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    config: Path
    seeds: list[int] = Field(default=[0, 1, 2], min_length=1)
    meta_steps: int = Field(default=2200, gt=0)
    top_arch: str | None = Field(default=None, description="the top's hidden layers: '64,64' or '' (linear)")
    log_std: float | None = None
    lr_k: float | None = None
    context: str | None = Field(default=None, description="override the config's context")
    variant: str | None = Field(default=None, description="this variant's name (default: the run name)")
    out: Path = Path("rein2_results/transfer_tune")


def run_tops(args: TopsArgs) -> None:
    """Train and score one top per seed under ``out/<variant>/`` (finished seeds skipped)."""
    torch.set_num_threads(1)
    cfg = varied(load_transfer(args.config), args.top_arch, args.log_std, args.lr_k)
    if args.context:
        cfg = cfg.model_copy(update={"context": args.context})
    variant = args.variant or cfg.run.name
    out = args.out / variant
    (out / "models").mkdir(parents=True, exist_ok=True)
    backend = make_backend("vector")
    threshold = family(cfg).threshold
    for seed in args.seeds:
        path = out / f"seed{seed}.json"
        if path.exists():
            continue
        start = time.time()
        with tempfile.TemporaryDirectory() as runs:  # rein2 train's run; its CSV and top are kept
            run = train(run_config(cfg, seed, args.meta_steps), out_dir=runs)
            shutil.copy(run.run_dir / "meta_steps" / "progress.csv", out / f"seed{seed}.csv")
            shutil.copy(run.run_dir / "models" / "meta.zip", out / "models" / f"seed{seed}.zip")
            with (run.run_dir / "meta_steps" / "progress.csv").open() as f:
                last = list(csv.DictReader(f))[-1]
        model = run.models["meta"]
        members = zero_shot(cfg, model, seed, backend)
        held = [m["score"] for m in members.values() if m["group"] == "held_out"]
        result = {
            "config": str(args.config),
            "variant": variant,
            "seed": seed,
            "overrides": {
                "top_arch": args.top_arch,
                "log_std": args.log_std,
                "lr_k": args.lr_k,
                "context": args.context,
            },
            "meta_steps": args.meta_steps,
            "pretrain_inner_steps": run.inner_steps,
            "train_last_mean": float(last["inner/score"]),
            "held_out_mean": float(np.mean(held)),
            "held_out_solved": int(sum(s >= threshold for s in held)),
            "threshold": threshold,
            "held_out_n": len(held),
            "members": members,
            "seconds": time.time() - start,
        }
        path.write_text(json.dumps(result, indent=1))
        print(variant, seed, result["held_out_mean"], f"{result['held_out_solved']}/{len(held)}", flush=True)
    backend.close()
