"""Bar chart of benchmarks/one_agent.py's per-member scores (mean over seeds) for docs/record/transfer.md.

    python benchmarks/plot_one_agent.py benchmarks/results/one_agent/ --family hard \
        -o docs/img/hard_family_one_agent.png
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path)
    parser.add_argument("--family", default="hard")
    parser.add_argument("-o", "--output", type=Path, required=True)
    args = parser.parse_args()
    runs = [json.loads(p.read_text()) for p in sorted((args.results / args.family).glob("*.json"))]
    methods = sorted({r["method"] for r in runs})
    names = [(s, n) for s in ("train", "heldout") for n in runs[0]["scores"][s]]
    fig, ax = plt.subplots(figsize=(11, 4))
    width = 0.8 / len(methods)
    for k, method in enumerate(methods):
        mine = [r for r in runs if r["method"] == method]
        means = [np.mean([r["scores"][s][n] for r in mine]) for s, n in names]
        seeds = ",".join(str(r["seed"]) for r in mine)
        ax.bar(np.arange(len(names)) + k * width, means, width, label=f"{method} (seeds {seeds})")
    ax.axhline(475, color="k", ls="--", lw=0.8, label="solved (475)")
    ax.axvline(sum(s == "train" for s, _ in names) - 0.5 + 0.4, color="gray", lw=0.8)
    ax.set_xticks(np.arange(len(names)) + 0.4 - width / 2)
    ax.set_xticklabels(
        [f"{n}{'*' if s == 'heldout' else ''}" for s, n in names], rotation=60, ha="right", fontsize=8
    )
    ax.set_ylabel("100-episode mean return")
    ax.set_title(f"One policy for the {args.family} CartPole family (* = held-out member)")
    ax.set_ylim(0, 600)
    ax.legend(fontsize=8, loc="upper center", ncol=3)
    fig.tight_layout()
    args.output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
