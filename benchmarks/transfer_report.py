"""Tables of the conditioned-top study, from the committed per-trial JSON files (markdown on stdout).

    python benchmarks/transfer_report.py benchmarks/results/transfer_tune
    python benchmarks/transfer_report.py benchmarks/results/transfer_heldout \
        --race benchmarks/results/transfer_heldout/race

Zero-shot table: per variant, over its seeds, the held-out members' 100-episode scores (mean, and
how many member x seed pairs reach 475) and the training members'. Race table (``--race``: the JSON
files of ``transfer_race.py --json``): per contestant, the share of member x seed pairs with a
confirmed solver within 2 000 inner steps and within the budget, and the median steps.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

import numpy as np

THRESHOLD = 475.0
TARGET = 2_000


def zero_shot_table(root: Path) -> list[str]:
    lines = [
        "| variant | seeds | pre-training inner steps (mean) | held-out mean | held-out solved"
        " | training mean"
        " | training solved |",
        "|---|---|---|---|---|---|---|",
    ]
    for variant in sorted(p for p in root.iterdir() if p.is_dir() and p.name != "race"):
        trials = [json.loads(p.read_text()) for p in sorted(variant.glob("seed*.json"))]
        if not trials:
            continue
        cells = []
        for group in ("held_out", "training"):
            scores = [m["score"] for t in trials for m in t["members"].values() if m["group"] == group]
            cells += [f"{np.mean(scores):.1f}", f"{sum(s >= THRESHOLD for s in scores)}/{len(scores)}"]
        seeds = ", ".join(str(t["seed"]) for t in trials)
        pre = np.mean([t["pretrain_inner_steps"] for t in trials])
        lines.append(f"| {variant.name} | {seeds} | {pre:,.0f} | " + " | ".join(cells) + " |")
    return lines


def per_member_table(root: Path, variant: str) -> list[str]:
    trials = [json.loads(p.read_text()) for p in sorted((root / variant).glob("seed*.json"))]
    if not trials:
        return []
    seeds = [t["seed"] for t in trials]
    lines = [f"| member ({variant}) | group | signs | " + " | ".join(f"seed {s}" for s in seeds) + " |"]
    lines.append("|---|---|---|" + "---|" * len(seeds))
    for name, m in trials[0]["members"].items():
        scores = " | ".join(f"{t['members'][name]['score']:.1f}" for t in trials)
        lines.append(f"| {name} | {m['group']} | {tuple(m['signs'])} | {scores} |")
    return lines


def race_table(race: Path) -> list[str]:
    steps: dict[str, list[int | None]] = defaultdict(list)
    zero: dict[str, list[float]] = defaultdict(list)
    budgets = set()
    for path in sorted(race.glob("*.json")):
        data = json.loads(path.read_text())
        budgets.add(data["budget"])
        for name, r in data["results"].items():
            steps[name].append(r["steps"])
            zero[name].append(r["zero_shot_score"])
    budget = max(budgets) if budgets else 0
    lines = [
        f"| contestant | pairs | zero-shot mean | solved <= {TARGET:,} | solved <= {budget:,} | median steps"
        " (unsolved = budget) |",
        "|---|---|---|---|---|---|",
    ]
    for name, values in steps.items():
        n = len(values)
        within = sum(v is not None and v <= TARGET for v in values)
        solved = sum(v is not None for v in values)
        median = float(np.median([budget if v is None else v for v in values]))
        lines.append(
            f"| {name} | {n} | {np.mean(zero[name]):.1f} | {within}/{n} ({100 * within / n:.0f} %) | "
            f"{solved}/{n} | {median:,.0f} |"
        )
    return lines


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path)
    parser.add_argument("--race", type=Path)
    parser.add_argument("--members", nargs="*", default=[], help="variants to list per member")
    args = parser.parse_args(argv)
    print("\n".join(zero_shot_table(args.root)))
    for variant in args.members:
        print()
        print("\n".join(per_member_table(args.root, variant)))
    if args.race:
        print()
        print("\n".join(race_table(args.race)))


if __name__ == "__main__":
    main()
