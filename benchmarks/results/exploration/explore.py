"""One exploration trial: a config, dotted overrides and a seed -> one summary JSON in this folder.

Kept beside its results as their provenance (the tuning-seed ablations of docs/reproduction.md
were run with it before benchmarks/study.py existed). Each JSON records the command that made it.

    python benchmarks/results/exploration/explore.py configs/cartpole_ppo_dqn.yaml --seed 0 \
        --steps 1000 --name cp-ppo-zeros --set hierarchy.nodes.0.outer.observation=zeros
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
import yaml

from rein2_tiers.config import parse_config
from rein2_tiers.run import train

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parents[1]))  # benchmarks/: the study runner's dotted overrides
from study import apply_override

WINDOW = 50


def snapshots(rows: list[dict[str, str]], leaf: str, points: list[int]) -> dict[int, dict[str, float]]:
    """Mean generated-agent score over meta-steps (t - 25, t + 25], and inner steps used by t."""
    scores = np.array([float(r[f"{leaf}/score"]) for r in rows])
    inner = [int(r["inner_steps"]) for r in rows]
    steps = np.array([int(r["meta_step"]) for r in rows])
    out = {}
    for t in points:
        if len(steps) and steps[-1] >= t:
            sel = (steps > t - WINDOW // 2) & (steps <= t + WINDOW // 2)
            out[t] = {"mean": float(scores[sel].mean()), "inner_steps": inner[int(np.searchsorted(steps, t))]}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, required=True, help="meta-steps")
    parser.add_argument("--name", required=True, help="trial name; the file is NAME-sSEED.json")
    parser.add_argument("--set", nargs="*", default=[], metavar="PATH=VALUE", help="YAML-valued overrides")
    parser.add_argument("--snapshots", type=int, nargs="*", default=[75, 1000, 2500])
    parser.add_argument("--out", default=str(HERE))
    args = parser.parse_args()
    torch.set_num_threads(1)
    data = yaml.safe_load(Path(args.config).read_text())
    overrides = {}
    for item in args.set:
        key, raw = item.split("=", 1)
        overrides[key] = yaml.safe_load(raw)
        apply_override(data, key, overrides[key])
    data["seed"] = args.seed
    data["train"].update(
        meta_steps=args.steps, progress_bar=False, log_formats=["csv"], checkpoint_every=max(args.steps, 250)
    )
    cfg = parse_config(data)
    leaf = cfg.hierarchy.nodes[-1].id
    start, error, rows, prepared, inner_steps = time.time(), None, [], None, None
    with tempfile.TemporaryDirectory() as out:
        try:
            result = train(cfg, out_dir=out)
            with open(result.run_dir / "meta_steps" / "progress.csv") as f:
                rows = list(csv.DictReader(f))
            prepared = {"mean": result.leaves[leaf].mean, "std": result.leaves[leaf].std}
            inner_steps = result.inner_steps
        except Exception as err:  # a run that dies is a result too
            error = f"{type(err).__name__}: {err}"[:500]
    scores = [float(r[f"{leaf}/score"]) for r in rows]
    summary = {
        "command": "python benchmarks/results/exploration/explore.py " + " ".join(sys.argv[1:]),
        "name": args.name,
        "config": args.config,
        "seed": args.seed,
        "overrides": overrides,
        "meta_steps": args.steps,
        "wall_s": round(time.time() - start, 1),
        "error": error,
        "snapshots": snapshots(rows, leaf, args.snapshots),
        "last_quarter_mean": float(np.mean(scores[-len(scores) // 4 :])) if scores else None,
        "prepared": prepared,
        "inner_steps": inner_steps,
    }
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / f"{args.name}-s{args.seed}.json").write_text(json.dumps(summary, indent=1))
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
