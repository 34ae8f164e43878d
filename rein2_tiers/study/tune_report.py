"""``report.md`` of a search: every point, best first, from its point records.

A point's record is ``points/t0003.json``; ``points.jsonl`` folds them all into one file, the one
committed (beside ``trials.csv``, its seed trials' table), so a search rebuilds from it alone.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from rein2_tiers.study.search import SearchFile


def _fmt(value: Any) -> str:
    return f"{value:.3g}" if isinstance(value, float) else str(value)


POINTS = "points.jsonl"


def read_points(out: Path) -> list[dict[str, Any]]:
    """Every point record, in number order: ``points.jsonl``'s, each replaced by its file when present."""
    records: dict[int, dict[str, Any]] = {}
    if (out / POINTS).is_file():
        for line in (out / POINTS).read_text().splitlines():
            if line:
                rec = json.loads(line)
                records[rec["number"]] = rec
    for p in sorted((out / "points").glob("t*.json")):
        rec = json.loads(p.read_text())
        records[rec["number"]] = rec
    return [records[n] for n in sorted(records)]


def write_points(out: Path) -> Path:
    """Fold the point records into ``points.jsonl`` (atomically); its path."""
    path = out / POINTS
    tmp = out / f"{POINTS}.tmp"
    tmp.write_text("".join(json.dumps(r) + "\n" for r in read_points(out)))
    tmp.replace(path)
    return path


def tune_report(search: SearchFile, out: Path) -> str:
    """The markdown table of a search's points (complete by objective, then pruned, then failed)."""
    records = read_points(out)
    obj = search.search.objective
    sign = -1.0 if obj.direction == "maximize" else 1.0
    order = {"complete": 0, "pruned": 1}
    records.sort(key=lambda r: (order.get(r["state"], 2), sign * (r["value"] or 0.0), r["number"]))
    done = [r for r in records if r["state"] == "complete"]
    g = search.group
    at = obj.snapshot or (g.snapshots[-1] if g.snapshots else g.meta_steps)
    what = {"score": f"generated score at meta-step {at or 'T'}", "prepared": "prepared agent's score"}.get(
        obj.metric, "mean generated score over the last quarter"
    )
    lines = [
        f"# Search {search.name}",
        "",
        *([search.description, ""] if search.description else []),
        f"Objective: {obj.direction} the {what} ({g.window_kind} window {g.window}) of "
        f"{obj.leaf or 'the leaves (mean)'}, mean over seeds {g.seeds}; config `{g.config}`. "
        f"Points: {len(records)} ({len(done)} complete, "
        f"{sum(r['state'] == 'pruned' for r in records)} pruned, "
        f"{sum(r['state'] not in order for r in records)} failed) of {search.search.n_trials}; "
        f"sampler {search.search.sampler.name} seed {search.search.sampler.seed}, "
        f"pruner {search.search.pruner.name}.",
        "",
        "| point | state | objective (per seed) | last step reported | parameters |",
        "|---|---|---|---|---|",
    ]
    for r in records:
        seeds = " / ".join("—" if v is None else f"{v:.3g}" for v in r["per_seed"])
        value = (
            f"**{r['value']:.4g}** ({seeds})" if r["value"] is not None else (f"({seeds})" if seeds else "—")
        )
        last = max((int(k) for k in r["intermediate"]), default=None)
        params = ", ".join(f"`{k}`={_fmt(v)}" for k, v in r["params"].items())
        state = r["state"] if r["state"] in order else f"failed: {str(r['why'])[:60]}"
        lines.append(f"| {r['number']} | {state} | {value} | {'—' if last is None else last} | {params} |")
    return "\n".join(lines) + "\n"


def write_tune_report(search: SearchFile, out: Path, study: Any = None) -> Path:
    """Write ``report.md`` beside the points; its path."""
    path = out / "report.md"
    path.write_text(tune_report(search, out))
    return path
