"""Reproduce the shape of the paper's Table 1: mean generated-agent score at meta-step snapshots.

For each config and seed it trains a run, then reports, at each snapshot t, the mean score of
the agents generated in the window [t - w/2, t + w/2) (the generated agent, not the best so far),
the inner-env steps consumed by t, and the final 100-episode score of the prepared agent.

    python benchmarks/paper_table.py configs/cartpole_ppo_dqn.yaml --seeds 0 1 2 --snapshots 75 1000 2000
"""

from __future__ import annotations

import argparse
import csv
import tempfile

import numpy as np

from rein2_tiers.config import load_config
from rein2_tiers.run import train, with_overrides


def _scores(run_dir, leaf: str) -> tuple[np.ndarray, np.ndarray]:
    with open(run_dir / "meta_steps" / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    return np.array([float(r[f"{leaf}/score"]) for r in rows]), np.array(
        [int(r["inner_steps"]) for r in rows]
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("configs", nargs="+")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--snapshots", type=int, nargs="+", default=[75, 1000, 2000])
    parser.add_argument("--window", type=int, default=50, help="meta-steps averaged around each snapshot")
    args = parser.parse_args()
    header = "| config | seed | " + " | ".join(f"score @ {t} (inner steps)" for t in args.snapshots)
    print(header + " | prepared agent (100 ep.) |")
    print("|" + "---|" * (3 + len(args.snapshots)))
    for path in args.configs:
        base = load_config(path)
        leaf = base.hierarchy.nodes[-1].id
        per_seed = []
        for seed in args.seeds:
            cfg = with_overrides(base, seed=seed, meta_steps=max(args.snapshots))
            cfg = cfg.model_copy(
                update={"train": cfg.train.model_copy(update={"progress_bar": False, "log_formats": ["csv"]})}
            )
            with tempfile.TemporaryDirectory() as out:
                result = train(cfg, out_dir=out)
                scores, inner = _scores(result.run_dir, leaf)
            cells, snap = [], []
            for t in args.snapshots:
                lo, hi = max(0, t - args.window // 2), min(len(scores), t + args.window // 2)
                snap.append(scores[lo:hi].mean())
                cells.append(f"{snap[-1]:.1f} ({inner[min(t, len(inner)) - 1]:,})")
            per_seed.append(snap)
            final = result.leaves[leaf]
            print(
                f"| {base.name} | {seed} | " + " | ".join(cells) + f" | {final.mean:.1f} ± {final.std:.1f} |",
                flush=True,
            )
        mean = np.mean(per_seed, axis=0)
        print(f"| {base.name} | mean | " + " | ".join(f"{m:.1f}" for m in mean) + " | |")


if __name__ == "__main__":
    main()
