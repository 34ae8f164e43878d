"""Tables of the conditioned-top study, from the per-trial JSON files (markdown, on stdout and ``out``).

The study function ``transfer-report`` (the ``report`` of the ``transfer_*_tops.yaml`` and
``transfer_*_race.yaml`` studies): ``root`` is a ``transfer-tops`` results folder, ``race`` a
``transfer-race`` one.

Zero-shot table: per variant, over its seeds, the held-out members' 100-episode scores (mean, and
how many member x seed pairs reach the solve threshold: the trial's ``threshold``, 475 for the
CartPole files written before it was recorded) and the training members'. Race table (``race``: the JSON
files of ``transfer-race``): per contestant, the share of member x seed pairs with a
confirmed solver within 2 000 inner steps and within the budget, and the median steps.
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict

from rein2_tiers.evaluation.accounting import break_even as saved_and_tasks
from rein2_tiers.evaluation.accounting import capped
from rein2_tiers.paper_values import solve_threshold

TARGET = 2_000


def threshold_of(trial: dict) -> float:
    """A trial's solve threshold (its family's ``reward_threshold``)."""
    if "threshold" in trial:
        return float(trial["threshold"])
    cartpole = solve_threshold("CartPole-v1")  # the records made before thresholds were recorded
    assert cartpole is not None
    return cartpole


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
            members = [(m, threshold_of(t)) for t in trials for m in t["members"].values()]
            pairs = [(m["score"], th) for m, th in members if m["group"] == group]
            solved = sum(s >= th for s, th in pairs)
            cells += [f"{np.mean([s for s, _ in pairs]):.1f}", f"{solved}/{len(pairs)}"]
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
        signs = tuple(m["signs"]) if "signs" in m else "-"
        lines.append(f"| {name} | {m['group']} | {signs} | {scores} |")
    return lines


def race_table(race: Path) -> list[str]:
    steps: dict[str, list[int | None]] = defaultdict(list)
    zero: dict[str, list[float]] = defaultdict(list)
    budgets = set()
    for path in sorted(race.glob("*.json")):
        data = json.loads(path.read_text())
        budgets.add(data["budget"])
        for name, r in data["results"].items():
            over = r["steps"] is not None and r["steps"] > data["budget"]  # read nothing past the budget
            steps[name].append(None if over else r["steps"])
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


def paired_table(race: Path, top: str = "probe_top", frozen: str = "untrained_top") -> list[str]:
    """Learning (trained) top vs a frozen (untrained) top, paired by seed: zero-shot score and steps."""
    by_seed: dict[int, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    for path in sorted(race.glob("*.json")):
        data = json.loads(path.read_text())
        for name in (top, frozen):
            r = data["results"].get(name)
            if r is not None:
                by_seed[data["seed"]][f"{name}:score"].append(r["zero_shot_score"])
                steps = capped(r["steps"], data["budget"])
                by_seed[data["seed"]][f"{name}:steps"].append(steps)
    lines = [
        f"| seed | {top} zero-shot | {frozen} zero-shot | difference | {top} steps (mean)"
        f" | {frozen} steps (mean) |",
        "|---|---|---|---|---|---|",
    ]
    diffs = []
    for seed, cols in sorted(by_seed.items()):
        a, b = np.mean(cols[f"{top}:score"]), np.mean(cols[f"{frozen}:score"])
        diffs.append(a - b)
        lines.append(
            f"| {seed} | {a:.1f} | {b:.1f} | {a - b:+.1f} | {np.mean(cols[f'{top}:steps']):,.0f} | "
            f"{np.mean(cols[f'{frozen}:steps']):,.0f} |"
        )
    if len(diffs) > 1:
        se = float(np.std(diffs, ddof=1) / np.sqrt(len(diffs)))
        wins = sum(d > 0 for d in diffs)
        lines.append(
            f"| mean | | | {np.mean(diffs):+.1f} (s.e. {se:.1f}; ahead on {wins} of {len(diffs)}) | | |"
        )
    return lines


def break_even(root: Path, race: Path, top: str, variant: str, baseline: str) -> str:
    """Pre-training cost / (baseline's mean steps - the top's), unsolved races counted at the budget."""
    trials = [json.loads(p.read_text()) for p in (root / variant).glob("seed*.json")]
    data = [json.loads(p.read_text()) for p in race.glob("*.json")]
    if not trials or not data or any(top not in d["results"] or baseline not in d["results"] for d in data):
        return ""  # that top or baseline did not race here
    cost = float(np.mean([t["pretrain_inner_steps"] for t in trials]))
    budget = max(d["budget"] for d in data)
    # each race file's steps capped at its own budget first
    ours = [capped(d["results"][top]["steps"], d["budget"]) for d in data]
    theirs = [capped(d["results"][baseline]["steps"], d["budget"]) for d in data]
    saved, tasks = saved_and_tasks(cost, ours, theirs, budget)
    return (
        f"{top}: pre-training {cost:,.0f} inner steps; saves {saved:,.0f} steps per new task against"
        f" {baseline} "
        f"(unsolved races counted at the budget, on both sides) -> breaks even after {tasks:,.0f} new tasks"
    )


class ReportArgs(BaseModel):
    """A ``transfer-tops`` results folder, optionally a ``transfer-race`` one, and where to write."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    root: Path
    race: Path | None = None
    members: list[str] = []
    out: Path | None = None


def run_report(args: ReportArgs) -> str:
    """The tables as markdown: printed, and written to ``out`` when given."""
    parts = ["\n".join(zero_shot_table(args.root))]
    parts += ["\n".join(per_member_table(args.root, variant)) for variant in args.members]
    if args.race:
        parts += ["\n".join(race_table(args.race)), "\n".join(paired_table(args.race))]
        notes = [
            break_even(args.root, args.race, top, variant, baseline)
            for top, variant in (("probe_top", "probe"), ("descriptor_top", "descriptor"))
            for baseline in ("two_tier", "untrained_top")
        ]
        parts.append("\n".join(note for note in notes if note))
    text = "\n\n".join(parts) + "\n"
    print(text, end="")
    if args.out is not None:
        args.out.write_text(text)
    return text
