"""``report.md`` from the trial files: one row per (config, variant[, leaf]), mean ± std over seeds.

Everything here reads only the trial files (``<trial>.json`` / ``.csv``) or, where they are absent,
the committed table ``trials.csv`` (:mod:`rein2_tiers.study.record`), the study file and the configs
it names, so a report is rebuilt from a clone with ``rein2 study report``.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rein2_tiers.paper_values import PAPER_TABLE1, paper_key
from rein2_tiers.study.cells import LEGEND as CELLS_LEGEND
from rein2_tiers.study.cells import cells_table
from rein2_tiers.study.format import read_progress
from rein2_tiers.study.metrics import WINDOW_TEXT
from rein2_tiers.study.record import TABLE, cell_text, cell_value, load_summary, raw_rows, write_table
from rein2_tiers.study.schema import StudyFile
from rein2_tiers.study.trials import Trial, trial_status

LEGEND = (
    "The table below the cells, per trials entry: "
    "Score @ t: mean score of the generated agents in the meta-step window [t - w/2, t + w/2), "
    "mean ± std over seeds (the paper's Table 1 cell beside it when t is one of its snapshots). "
    "Best @ t: best-so-far (re-checked) agent's score. Inner steps @ t: inner-env steps consumed by "
    "meta-step t (mean over seeds). Prepared: the best agent's final score on fresh episodes, per "
    "seed. Solved: seeds whose prepared agent reaches the env's threshold. First ≥ threshold: "
    "meta-step (inner steps) of the first generated agent, per seed."
)


def mean_std(values: Sequence[float | None], fmt: str = "{:.1f}", *, count_missing: bool = True) -> str:
    """``mean ± std`` over the values that exist (``-`` if none); ``(n=k)`` when some are missing."""
    vals = [v for v in values if v is not None]
    if not vals:
        return "-"
    text = fmt.format(float(np.mean(vals)))
    if len(vals) > 1:
        text += " ± " + fmt.format(float(np.std(vals)))
    if count_missing and len(vals) < len(values):
        text += f" (n={len(vals)})"
    return text


def _steps(values: Sequence[float | None]) -> str:
    vals = [v for v in values if v is not None]
    return f"{np.mean(vals):,.0f}" if vals else "-"


def _first(entries: Sequence[dict[str, int] | None]) -> str:
    cells = [f"{e['meta_step']} ({e['inner_steps']:,})" if e else "-" for e in entries]
    return ", ".join(cells)


def _group_table(
    group_config: str,
    variants: Sequence[str],
    members: list[Trial],
    finished: dict[str, dict[str, Any]],
    out: Path,
) -> list[str]:
    first = members[0]
    snaps = first.snapshots
    key = paper_key(first.paper) if first.paper else None
    paper = PAPER_TABLE1.get(key) if key else None
    # The legend describes the centred window; another kind says its own bounds in the heading.
    kind = (
        "" if first.window_kind == "centred" else f", {first.window_kind}: {WINDOW_TEXT[first.window_kind]}"
    )
    lines = [f"## {first.label} ({group_config}), window {first.window}{kind}", ""]
    lines += cells_table(members, variants, finished, out, paper)
    head = ["variant", "seeds"]
    for t in snaps:
        head.append(f"score @ {t}")
        if paper and t in paper:
            head.append(f"paper @ {t}")
        head += [f"best @ {t}", f"inner steps @ {t}"]
    head += ["prepared (per seed)", "solved", "first ≥ threshold", "wall s"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for variant in variants:
        rows = [finished[t.id] for t in members if t.variant == variant and t.id in finished]
        if not rows:
            continue
        for leaf in first.leaves:
            label = variant if len(first.leaves) == 1 else f"{variant} / {leaf}"
            entries = [r["leaves"][leaf] for r in rows]
            cells = [label, ", ".join(str(r["seed"]) for r in rows)]
            for i, t in enumerate(snaps):
                cells.append(mean_std([e["snapshots"][i]["score"] for e in entries]))
                if paper and t in paper:
                    cells.append(f"{paper[t]:g}")
                cells.append(mean_std([e["snapshots"][i]["best"] for e in entries]))
                cells.append(_steps([e["snapshots"][i]["inner_steps"] for e in entries]))
            prepared = [e["prepared"] for e in entries]
            cells.append(", ".join(f"{p['mean']:.1f}" for p in prepared))
            solved = [p["solved"] for p in prepared]
            cells.append("-" if None in solved else f"{sum(solved)}/{len(solved)}")
            firsts = [e["first_solved"]["generated"] if e["first_solved"] else None for e in entries]
            cells.append(_first(firsts))
            cells.append(f"{np.mean([r['wall_seconds'] for r in rows]):.0f}")
            lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    return lines


def _finished_summaries(
    trials: Sequence[Trial], out: Path, status: dict[str, str] | None = None
) -> dict[str, dict[str, Any]]:
    """Trial id -> its JSON summary, for the finished trials only."""
    status = status or {t.id: trial_status(t, out) for t in trials}
    return {t.id: load_summary(out, t.id) for t in trials if status[t.id] == "finished"}


def make_report(study: StudyFile, trials: Sequence[Trial], out: Path) -> str:
    """report.md: one row per (config, variant[, leaf]) with mean ± std over its finished seeds."""
    lines = [f"# Study {study.name}", ""]
    if study.description:
        lines += [study.description, ""]
    lines += [CELLS_LEGEND, "", LEGEND, ""]
    status = {t.id: trial_status(t, out) for t in trials}
    finished = _finished_summaries(trials, out, status)
    for g, group in enumerate(study.trials):
        members = [t for t in trials if t.group == g]
        if members:
            lines += _group_table(group.config, list(group.variants), members, finished, out)
    unfinished = [t for t in trials if status[t.id] != "finished"]
    lines += [f"## Unfinished trials ({len(unfinished)} of {len(trials)})", ""]
    for t in unfinished:
        note = status[t.id]
        err = out / "runs" / f"{t.id}.error"
        if err.is_file():
            note += ": " + err.read_text().strip()
        progress = out / "runs" / t.id / "meta_steps" / "progress.csv"
        if status[t.id] == "partial" and progress.is_file():
            cols = read_progress(progress)
            done_steps = int(cols["meta_step"][-1]) if cols else 0
            note += f" ({done_steps} of {t.config.train.meta_steps} meta-steps logged)"
        lines.append(f"- {t.id}: {note}")
    if not unfinished:
        lines.append("none")
    return "\n".join(lines) + "\n"


def write_report(study: StudyFile, trials: Sequence[Trial], out: Path) -> str:
    text = make_report(study, trials, out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.md").write_text(text)
    return text


def write_plots(study: StudyFile, trials: Sequence[Trial], out: Path) -> list[Path]:
    """``<study>/<label>.png`` per trials entry: its finished trials' curves (``rein2 plot``); and
    ``<study>/cells.png``: the Table 1 cells, read by t, with their intervals and the paper's figures."""
    from rein2_tiers.plot import plot
    from rein2_tiers.study.cells_plot import write_cells_plot

    written = []
    for g in range(len(study.trials)):
        members = [
            t
            for t in trials
            if t.group == g and trial_status(t, out) == "finished" and (out / f"{t.id}.csv").is_file()
        ]  # a trial recorded only in trials.csv has no curve to draw: a rerun makes it
        if members:
            paper = [members[0].paper] if members[0].paper else []
            csvs = [out / f"{t.id}.csv" for t in members]
            written.append(plot(csvs, out / f"{members[0].label}.png", paper=paper, title=members[0].label))
    cells = write_cells_plot(study, trials, _finished_summaries(trials, out), out)
    return written + ([cells] if cells else [])


def rehash(trials: Sequence[Trial], out: Path) -> list[str]:
    """Re-stamp finished trials whose only difference is the config hash; the old one is kept.

    Only for changes of rein2_tiers that keep a config's behaviour (checked elsewhere: the main job
    gives the same numbers before and after); a trial that must train longer is left alone.
    """
    lines = []
    rows = raw_rows(out)
    for trial in trials:
        path = out / f"{trial.id}.json"
        if not path.is_file():
            row = rows.get(trial.id)
            if row and _rehash_row(row, trial):
                old = cell_value(row["rehashed_from"])
                lines.append(f"rehashed {trial.id} in {TABLE}: {old} -> {trial.config_hash}")
            continue
        data = json.loads(path.read_text())
        same_plan = data.get("snapshots") == list(trial.snapshots) and data.get("window") == trial.window
        long_enough = int(data.get("meta_steps", 0)) >= trial.config.train.meta_steps
        if data.get("config_hash") == trial.config_hash or not (same_plan and long_enough):
            continue
        data["rehashed_from"] = data["config_hash"]
        data["config_hash"] = trial.config_hash
        path.write_text(json.dumps(data, indent=1) + "\n")
        lines.append(f"rehashed {trial.id}: {data['rehashed_from']} -> {trial.config_hash}")
    if any(f" in {TABLE}:" in line for line in lines):
        write_table(out, rows.values())
    return lines


def _rehash_row(row: dict[str, str], trial: Trial) -> bool:
    """Re-stamp a trial recorded only in ``trials.csv`` (the same checks as its JSON's)."""
    data = {k: cell_value(v) for k, v in row.items()}
    same_plan = data.get("snapshots") == list(trial.snapshots) and data.get("window") == trial.window
    long_enough = int(data.get("meta_steps", 0)) >= trial.config.train.meta_steps
    if data.get("config_hash") == trial.config_hash or not (same_plan and long_enough):
        return False
    row["rehashed_from"] = row["config_hash"]
    row["config_hash"] = cell_text(trial.config_hash)
    return True
