"""``factory_report.md``: does each tier add to the one below, at equal inner-env steps per leaf?

Written beside ``report.md`` for a study with ``factory_report: true``. The trials are read per
*task*: a leaf's env id and kwargs, so a factory's leaf and the two-tier run on the same task line
up. Each trials entry is one condition (its ``label``; a variant name is appended when there are
several). Per condition and task: the generated-agent mean over the first and the last quarter of
the run, the mean over the first ``S`` inner steps of that leaf (S = the smallest budget any trial
of the task reached: the fair axis, since a factory's tiers above the leaves consume no inner
steps of their own), the prepared agent's 100-episode score, and the leaf's inner steps to its
first confirmed solver (best-so-far >= the solve threshold); per condition and meta-learner: mean
reward over the first and last 50 meta-steps.

After a run, each finished factory trial's root models (e.g. the trained top) are copied to
``<study>/models/<trial>-<node>.zip`` for a transfer study to start from (``learner.init_from``).
"""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rein2_tiers.study.format import leaf_curve, task_name
from rein2_tiers.study.metrics import mean_within
from rein2_tiers.study.record import load_summary
from rein2_tiers.study.report import mean_std
from rein2_tiers.study.schema import StudyFile
from rein2_tiers.study.trials import Trial, trial_status


def _condition(trial: Trial, group_variants: int) -> str:
    return trial.label if group_variants == 1 else f"{trial.label}/{trial.variant}"


def collect(study: StudyFile, trials: Sequence[Trial], out: Path) -> list[dict[str, Any]]:
    """One record per finished trial and leaf: condition, task, seed and its numbers.

    A trial recorded only in ``trials.csv`` has no curve here: its record carries the curve's last
    inner steps and its mean over the first S steps as the table kept them (``steps`` is None).
    """
    records = []
    for trial in trials:
        if trial_status(trial, out) != "finished":
            continue
        data = load_summary(out, trial.id)
        n_variants = len(study.trials[trial.group].variants)
        csv_path = out / f"{trial.id}.csv"
        for leaf, entry in data["leaves"].items():
            kept = (data.get("curve") or {}).get(leaf, {})
            steps: np.ndarray | None
            score: np.ndarray | None
            best: np.ndarray | None
            if csv_path.is_file():
                steps, score, best = leaf_curve(csv_path, leaf, len(data["leaves"]) == 1)
                last = float(steps[-1])
            else:
                steps = score = best = None
                last = kept.get("curve_steps")
            first = (entry.get("first_solved") or {}).get("best")
            quarters = entry.get("quarters")
            if quarters is None and score is not None:  # trials summarised before quarters were kept
                quarter = max(1, len(score) // 4)
                quarters = {
                    "first": float(np.mean(score[:quarter])),
                    "last": float(np.mean(score[-quarter:])),
                }
            quarters = quarters or {"first": None, "last": None}
            records.append(
                {
                    "condition": _condition(trial, n_variants),
                    "task": task_name(entry),
                    "seed": trial.seed,
                    "leaf": leaf,
                    "first_quarter": quarters["first"],
                    "last_quarter": quarters["last"],
                    "prepared": entry["prepared"]["mean"],
                    "solved": entry["prepared"]["solved"],
                    "first_solver_steps": first["inner_steps"] if first else None,
                    "last_steps": last,
                    "kept_within": (kept.get("S"), kept.get("mean@S")),
                    "steps": steps,
                    "score": score,
                    "best": best,
                    "nodes": data.get("nodes", {}),
                }
            )
    return records


def _within(record: dict[str, Any], budget: float) -> float | None:
    """The record's mean over its first ``budget`` inner steps: from its curve, or as its row kept it."""
    if record["steps"] is not None:
        return mean_within(record["steps"], record["score"], budget)
    kept_budget, value = record["kept_within"]
    return value if kept_budget == budget else None


def _fmt(values: Sequence[float | None], fmt: str = "{:.1f}") -> str:
    return mean_std(values, fmt, count_missing=False)


def _seeds(rows: list[dict[str, Any]]) -> str:
    """The seeds, and how many leaves when several leaves of one run share the task."""
    seeds = sorted({r["seed"] for r in rows})
    text = ", ".join(map(str, seeds))
    return text if len(rows) == len(seeds) else f"{text} ({len(rows)} leaves)"


def _difference(a: Sequence[float | None], b: Sequence[float | None]) -> str:
    """Mean of the paired differences with its standard error (pairs where both exist)."""
    d = np.array([x - y for x, y in zip(a, b, strict=True) if x is not None and y is not None])
    if d.size < 2:
        return "-"
    return f"{d.mean():+.1f} ± {d.std(ddof=1) / np.sqrt(d.size):.1f}"


def _paired_lines(records: list[dict[str, Any]], budgets: dict[str, float]) -> list[str]:
    """Each entry's first variant against each other one, paired by seed and task (their differences)."""
    conditions = list(dict.fromkeys(r["condition"] for r in records))
    groups: dict[str, list[str]] = {}
    for cond in conditions:
        if "/" in cond:
            groups.setdefault(cond.split("/")[0], []).append(cond)
    lines: list[str] = []
    for members in groups.values():
        first = members[0]
        for other in members[1:]:
            mine = {(r["seed"], r["task"]): r for r in records if r["condition"] == first}
            theirs = {(r["seed"], r["task"]): r for r in records if r["condition"] == other}
            keys = sorted(set(mine) & set(theirs))
            if len(keys) < 2:
                continue
            a, b = [mine[k] for k in keys], [theirs[k] for k in keys]
            seeds = sorted({k[0] for k in keys})
            per_seed = [
                np.mean(
                    [
                        x["last_quarter"] - y["last_quarter"]
                        for x, y in zip(a, b, strict=True)
                        if x["seed"] == s
                    ]
                )
                for s in seeds
            ]
            within_b = [_within(y, budgets[y["task"]]) for y in b]
            if not lines:
                lines += [
                    "",
                    "Paired by seed and task: the first condition minus the other (mean ± standard error "
                    "over the pairs); seeds ahead: seeds whose mean last-quarter difference over their "
                    "tasks is > 0.",
                    "",
                    "| first - other | pairs | last quarter | @ S | prepared | seeds ahead |",
                    "|---|---|---|---|---|---|",
                ]
            lines.append(
                f"| {first} - {other} | {len(keys)} | "
                f"{_difference([x['last_quarter'] for x in a], [y['last_quarter'] for y in b])} | "
                f"{_difference([_within(x, budgets[x['task']]) for x in a], within_b)} | "
                f"{_difference([x['prepared'] for x in a], [y['prepared'] for y in b])} | "
                f"{sum(d > 0 for d in per_seed)}/{len(seeds)} |"
            )
    return lines


def make_factory_report(records: list[dict[str, Any]], title: str) -> str:
    lines = [f"# Factory study {title}", ""]
    if not records:
        return "\n".join([*lines, "No finished trials yet.", ""])
    tasks = sorted({r["task"] for r in records})
    conditions = list(dict.fromkeys(r["condition"] for r in records))
    budgets = {
        t: min(r["last_steps"] for r in records if r["task"] == t and r["last_steps"] is not None)
        for t in tasks
    }
    lines += [
        "Per leaf task (mean ± std over seeds). Quarters: mean generated-agent score over the first / last "
        "quarter of the run's meta-steps. @ S: mean score over the leaf's first S inner steps, S the "
        "smallest budget any trial of the task reached. Prepared: the best agent on 100 fresh episodes. "
        "First solver: the leaf's inner steps until the first agent confirmed >= 475 (per seed; - = none).",
        "",
        "| condition | task | seeds | first quarter | last quarter | @ S | S | prepared | solved "
        "| first solver (leaf inner steps) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for cond in conditions:
        for task in tasks:
            rows = sorted(
                (r for r in records if r["condition"] == cond and r["task"] == task), key=lambda r: r["seed"]
            )
            if not rows:
                continue
            within = [_within(r, budgets[task]) for r in rows]
            solved = [r["solved"] for r in rows]
            firsts = ", ".join(
                f"{r['first_solver_steps']:,}" if r["first_solver_steps"] else "-" for r in rows
            )
            lines.append(
                f"| {cond} | {task} | {_seeds(rows)} | "
                f"{_fmt([r['first_quarter'] for r in rows])} | {_fmt([r['last_quarter'] for r in rows])} | "
                f"{_fmt(within)} | {budgets[task]:,.0f} | {_fmt([r['prepared'] for r in rows])} | "
                f"{sum(bool(s) for s in solved)}/{len(solved)} | {firsts} |"
            )
    missing = sum(r["steps"] is None and _within(r, budgets[r["task"]]) is None for r in records)
    if missing:
        lines += [
            "",
            f"@ S leaves out {missing} leaf run(s) recorded only in trials.csv for another S "
            "(their curves are not here; a rerun of the study makes them).",
        ]
    lines += ["", "Per condition, over all its tasks and seeds:", ""]
    lines += ["| condition | last quarter | @ S | prepared | solved |", "|---|---|---|---|---|"]
    for cond in conditions:
        rows = [r for r in records if r["condition"] == cond]
        within = [_within(r, budgets[r["task"]]) for r in rows]
        lines.append(
            f"| {cond} | {_fmt([r['last_quarter'] for r in rows])} | {_fmt(within)} | "
            f"{_fmt([r['prepared'] for r in rows])} | {sum(bool(r['solved']) for r in rows)}/{len(rows)} |"
        )
    lines += _paired_lines(records, budgets)
    lines += ["", "Meta-learners: mean reward over the first / last 50 meta-steps (mean over seeds).", ""]
    lines += ["| condition | node | reward start | reward end |", "|---|---|---|---|"]
    for cond in conditions:
        by_seed = {r["seed"]: r["nodes"] for r in records if r["condition"] == cond}
        names = list(dict.fromkeys(n for nodes in by_seed.values() for n in nodes))
        for name in names:
            starts = [nodes[name]["reward_start"] for nodes in by_seed.values() if name in nodes]
            ends = [nodes[name]["reward_end"] for nodes in by_seed.values() if name in nodes]
            lines.append(f"| {cond} | {name} | {_fmt(starts, '{:.3f}')} | {_fmt(ends, '{:.3f}')} |")
    return "\n".join(lines) + "\n"


def write_factory_report(study: StudyFile, trials: Sequence[Trial], out: Path) -> str:
    text = make_factory_report(collect(study, trials, out), study.name)
    out.mkdir(parents=True, exist_ok=True)
    (out / "factory_report.md").write_text(text)
    return text


def keep_top_models(trials: Sequence[Trial], out: Path) -> list[Path]:
    """Copy each finished factory trial's root models to ``<study>/models/<trial>-<node>.zip``.

    Run directories are not committed; a trained top is what a transfer study starts from.
    """
    kept = []
    for trial in trials:
        if trial_status(trial, out) != "finished":
            continue
        if sum(n.env is None for n in trial.config.hierarchy.nodes) < 2:
            continue  # two tiers: nothing above the meta-learner to carry over
        for root in trial.roots:
            src = out / "runs" / trial.id / "models" / f"{root}.zip"
            dst = out / "models" / f"{trial.id}-{root}.zip"
            if src.is_file() and not dst.is_file():
                dst.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(src, dst)
                kept.append(dst)
    return kept
