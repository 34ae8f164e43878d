"""Plots of the conditioned-top study: training curves against inner steps, zero-shot scores per member.

    python benchmarks/transfer_plot.py benchmarks/results/transfer_heldout --variants probe descriptor \\
        --out docs/img/transfer

Writes ``<out>_curves.png`` (each seed's mean generated-agent score over the training members,
smoothed over 10 steps, against the inner steps of pre-training; one colour per variant) and
``<out>_members.png`` (each member's zero-shot 100-episode score, one dot per seed; held-out
members left of the line).
"""

from __future__ import annotations

import argparse
import csv
import json
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path)
    parser.add_argument("--variants", nargs="+", required=True)
    parser.add_argument("--out", default="docs/img/transfer")
    parser.add_argument("--threshold", type=float, default=475.0, help="the family's solve threshold (line)")
    args = parser.parse_args(argv)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, ax = plt.subplots(figsize=(7, 4))
    for colour, variant in zip(colours, args.variants, strict=False):
        for i, path in enumerate(sorted((args.root / variant).glob("seed*.csv"))):
            rows = list(csv.DictReader(path.open()))
            x = np.array([float(r["inner_steps"]) for r in rows])[9:] / 1e6
            score = "inner/score" if "inner/score" in rows[0] else "mean"  # a run's CSV, or an older record
            y = np.convolve([float(r[score]) for r in rows], np.ones(10) / 10, mode="valid")  # trailing 10
            ax.plot(x, y, color=colour, alpha=0.7, label=variant if i == 0 else None)
    ax.axhline(args.threshold, color="grey", ls=":", lw=1)
    ax.set_xlabel("pre-training inner steps (millions, probes included)")
    ax.set_ylabel("generated-agent score, mean over training members")
    ax.legend()
    fig.tight_layout()
    fig.savefig(f"{args.out}_curves.png", dpi=110)
    fig, ax = plt.subplots(figsize=(10, 4))
    names: list[str] = []
    for k, variant in enumerate(args.variants):
        trials = [json.loads(p.read_text()) for p in sorted((args.root / variant).glob("seed*.json"))]
        if not trials:
            continue
        names = list(trials[0]["members"])
        for j, name in enumerate(names):
            ys = [t["members"][name]["score"] for t in trials]
            xs = np.full(len(ys), j + (k - (len(args.variants) - 1) / 2) * 0.25)
            ax.scatter(xs, ys, s=14, color=colours[k], label=variant if j == 0 else None)
    held = sum(1 for name in names if trials[0]["members"][name]["group"] == "held_out")
    ax.axvline(held - 0.5, color="black", lw=1)
    ax.axhline(args.threshold, color="grey", ls=":", lw=1)
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=8)
    ax.set_ylabel("zero-shot score, 100 episodes")
    ax.set_title("held-out members (left of the line) and training members; one dot per seed")
    ax.legend()
    fig.tight_layout()
    fig.savefig(f"{args.out}_members.png", dpi=110)


if __name__ == "__main__":
    main()
