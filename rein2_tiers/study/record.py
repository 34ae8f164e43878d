"""``trials.csv``: a study's finished trials in one table, the part of its results worth keeping.

A finished trial writes ``<trial>.json`` (its summary) and ``<trial>.csv`` (its binned curve); both
stay in the results folder, never in git. The table holds one row per trial: the summary flattened
(``<leaf>/score@<t>``, ``<leaf>/prepared.mean``, ``<node>/reward_end``...) plus the few numbers the
reports read from the curve (``<leaf>/trailing@<t>`` and ``<leaf>/centred@<t>``, the window kind the
JSON does not hold; ``<leaf>/curve_steps`` and ``<leaf>/mean@S``, the factory report's fair budget).
The report and the runner read a trial from its JSON when there is one, else from its row, so a
committed table alone makes its trials finished and rebuilds its reports.

A cell holds a string as is and anything else as JSON (``null``, numbers, lists); a string that
would read as JSON is quoted. An empty cell is a key the trial does not have.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rein2_tiers.errors import ConfigError
from rein2_tiers.study.format import read_columns, read_json, task_name
from rein2_tiers.study.metrics import csv_window, mean_within

TABLE = "trials.csv"
_OWN = ("score", "best", "inner_steps", "rows", "window")  # a snapshot's keys, as <leaf>/<key>@<t>
_KINDS = ("trailing", "centred")
_cache: dict[Path, tuple[tuple[int, int], dict[str, dict[str, Any]]]] = {}


def cell_text(value: Any) -> str:
    """A value as a table cell: a string as is (quoted when it would read as JSON), else JSON."""
    if isinstance(value, str):
        try:
            json.loads(value)
        except ValueError:
            return value
        return json.dumps(value)
    return json.dumps(value)


def cell_value(text: str) -> Any:
    """The value of a non-empty table cell (the inverse of :func:`cell_text`)."""
    try:
        return json.loads(text)
    except ValueError:
        return text


def _curve_numbers(summary: dict[str, Any], csv_path: Path) -> dict[str, dict[str, Any]]:
    """Per leaf, what the reports read from the trial's CSV: the other window kind, the last steps."""
    if not csv_path.is_file():
        return {}
    cols = read_columns(csv_path)
    single = len(summary["leaves"]) == 1
    out: dict[str, dict[str, Any]] = {}
    for leaf, entry in summary["leaves"].items():
        own = summary.get("window_kind", "centred")
        numbers: dict[str, Any] = {}
        for kind in _KINDS:
            if kind != own:
                numbers[kind] = [
                    csv_window(summary, csv_path, leaf, i, kind) for i in range(len(entry["snapshots"]))
                ]
        steps = cols.get("inner_steps" if single else f"{leaf}/inner_steps")
        if steps is not None and len(steps):
            numbers["curve_steps"] = float(steps[-1])
        out[leaf] = numbers
    return out


def to_row(
    summary: dict[str, Any], csv_path: Path, budgets: dict[str, float] | None = None
) -> dict[str, str]:
    """One table row: the trial summary flattened, with the curve's numbers (``csv_path``) beside it.

    ``budgets`` (task -> S) adds ``<leaf>/S`` and ``<leaf>/mean@S``: the mean generated score over
    the leaf's first S inner steps, the factory report's fair axis, read while the curve exists.
    """
    row: dict[str, str] = {}
    for key, value in summary.items():
        if key in ("leaves", "nodes"):
            continue
        row[key] = cell_text(value)
    curve = _curve_numbers(summary, csv_path)
    for leaf, entry in summary["leaves"].items():
        for key, value in entry.items():
            if key == "snapshots":
                for snap in value:
                    for k in _OWN:
                        if k in snap:
                            row[f"{leaf}/{k}@{snap['meta_step']}"] = cell_text(snap[k])
            elif isinstance(value, dict) and key != "env_kwargs":
                for k, v in value.items():
                    row[f"{leaf}/{key}.{k}"] = cell_text(v)
            else:
                row[f"{leaf}/{key}"] = cell_text(value)
        numbers = curve.get(leaf, {})
        for kind in _KINDS:
            for snap, (v, mark) in zip(entry["snapshots"], numbers.get(kind, []), strict=False):
                row[f"{leaf}/{kind}@{snap['meta_step']}"] = cell_text(v)
                row[f"{leaf}/{kind}_read@{snap['meta_step']}"] = cell_text(mark)
        if "curve_steps" in numbers:
            row[f"{leaf}/curve_steps"] = cell_text(numbers["curve_steps"])
        budget = (budgets or {}).get(task_name(entry)) if "env_id" in entry else None
        if budget is not None and csv_path.is_file():
            cols = read_columns(csv_path)
            single = len(summary["leaves"]) == 1
            steps = cols["inner_steps" if single else f"{leaf}/inner_steps"]
            score = cols["score" if single else f"{leaf}/score"]
            row[f"{leaf}/S"] = cell_text(budget)
            row[f"{leaf}/mean@S"] = cell_text(mean_within(steps, score, budget))
    for node, entry in (summary.get("nodes") or {}).items():
        for k, v in entry.items():
            row[f"{node}/{k}"] = cell_text(v)
    if "nodes" not in summary:
        row["nodes"] = "absent"
    return row


def from_row(row: dict[str, str]) -> dict[str, Any]:
    """The trial summary of a table row (the JSON's keys the reports read, ``curve`` for the rest)."""
    cells = {k: cell_value(v) for k, v in row.items() if v != ""}
    summary: dict[str, Any] = {}
    leaves: dict[str, dict[str, Any]] = {}
    nodes: dict[str, dict[str, Any]] = {}
    curve: dict[str, dict[str, Any]] = {}
    leaf_ids = [k.split("/", 1)[0] for k in cells if k.endswith("/env_id")]
    snapshots = cells.get("snapshots") or []
    for key, value in cells.items():
        if "/" not in key:
            summary[key] = value
            continue
        owner, rest = key.split("/", 1)
        if owner not in leaf_ids:
            nodes.setdefault(owner, {})[rest] = value
            continue
        entry = leaves.setdefault(owner, {})
        name, at = rest.split("@", 1) if "@" in rest else (rest, None)
        if at is not None and name in _OWN:
            continue
        if at is not None or name in ("curve_steps", "S"):
            curve.setdefault(owner, {})[rest] = value
        elif "." in name:
            group, k = name.split(".", 1)
            entry.setdefault(group, {})[k] = value
        else:
            entry[name] = value
    for leaf, entry in leaves.items():
        entry["snapshots"] = [
            {"meta_step": t, **{k: cells[f"{leaf}/{k}@{t}"] for k in _OWN if f"{leaf}/{k}@{t}" in cells}}
            for t in snapshots
        ]
    summary["leaves"] = {leaf: leaves[leaf] for leaf in leaf_ids}
    if summary.pop("nodes", None) != "absent":
        summary["nodes"] = nodes
    summary["curve"] = curve
    return summary


def curve_value(summary: dict[str, Any], leaf: str, index: int, kind: str) -> tuple[float | None, str] | None:
    """A table row's reading of snapshot ``index`` in a window of ``kind`` (None: the row has none)."""
    numbers = (summary.get("curve") or {}).get(leaf)
    if numbers is None:
        return None
    t = summary["leaves"][leaf]["snapshots"][index]["meta_step"]
    if f"{kind}_read@{t}" not in numbers:
        return None
    return numbers.get(f"{kind}@{t}"), str(numbers[f"{kind}_read@{t}"])


def read_table(out: Path) -> dict[str, dict[str, Any]]:
    """Trial id -> its summary from ``<out>/trials.csv`` ({} without one); cached by the file's stamp."""
    path = out / TABLE
    try:
        st = path.stat()
    except OSError:
        return {}
    stamp = (st.st_mtime_ns, st.st_size)
    hit = _cache.get(path)
    if hit and hit[0] == stamp:
        return hit[1]
    rows = {}
    for n, row in raw_rows(out).items():
        try:
            rows[n] = from_row(row)
        except (AttributeError, KeyError, TypeError, ValueError) as err:
            raise ConfigError(
                f"{path}: trial {n}", f"not a trials.csv row ({type(err).__name__}: {err})"
            ) from None
    _cache[path] = (stamp, rows)
    return rows


def load_summary(out: Path, trial_id: str) -> dict[str, Any]:
    """A trial's summary: its JSON when there is one, else its table row, else {}."""
    data = read_json(out / f"{trial_id}.json")
    return data or read_table(out).get(trial_id, {})


def write_table(out: Path, rows: Iterable[dict[str, str]]) -> Path:
    """``<out>/trials.csv`` from rows (columns: the union, in first-seen order); atomic."""
    rows = list(rows)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    path = out / TABLE
    tmp = out / f"{TABLE}.tmp.{os.getpid()}"
    tmp.write_text(text.getvalue())
    tmp.replace(path)
    return path


def raw_rows(out: Path) -> dict[str, dict[str, str]]:
    """Trial id -> its row of ``<out>/trials.csv`` as written (the cells that are not empty)."""
    path = out / TABLE
    if not path.is_file():
        return {}
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            if "trial" not in (reader.fieldnames or []):
                raise ConfigError(str(path), "not a trials table: it has no 'trial' column")
            return {r["trial"]: {k: v for k, v in r.items() if k is not None and v} for r in reader}
    except (OSError, UnicodeDecodeError, csv.Error) as err:
        raise ConfigError(str(path), f"cannot read: {err}") from None


def budgets(summaries: Sequence[dict[str, Any]]) -> dict[str, float]:
    """Task -> S, the smallest last inner-step count any of the trials' leaves of that task reached."""
    out: dict[str, float] = {}
    for s in summaries:
        for leaf, entry in s.get("leaves", {}).items():
            steps = leaf_steps(s, leaf)
            if steps is not None and "env_id" in entry:
                task = task_name(entry)
                out[task] = min(out.get(task, np.inf), steps)
    return out


def leaf_steps(summary: dict[str, Any], leaf: str) -> float | None:
    """The leaf's inner steps at its curve's last row (from the row, or None when unknown)."""
    return (summary.get("curve") or {}).get(leaf, {}).get("curve_steps")


def record(out: Path, trial_ids: Sequence[str] | None = None) -> Path | None:
    """Rebuild ``<out>/trials.csv`` from every trial JSON in ``out`` (fresh rows) and the rows kept
    from before for trials that have none here; None when there is neither.

    ``trial_ids`` (the study's trials, in order) orders the table, then the other trials' rows; the
    factory budgets S are taken over the study's trials (all of them without ``trial_ids``).
    """
    kept = raw_rows(out)
    jsons = {p.stem: read_json(p) for p in sorted(out.glob("*.json"))}
    jsons = {k: v for k, v in jsons.items() if "config_hash" in v and v.get("trial") == k}
    if not jsons and not kept:
        return None
    order = [t for t in trial_ids or [] if t in jsons or t in kept]
    ids = order + sorted((set(jsons) | set(kept)) - set(order))
    scope = set(order) if trial_ids else set(ids)
    table = read_table(out)
    known = [
        {**jsons[t], "curve": _last_steps(out / f"{t}.csv", jsons[t])} if t in jsons else table[t]
        for t in ids
        if t in scope and (t in jsons or t in table)
    ]
    task_budgets = budgets(known)
    rows = [
        to_row(jsons[t], out / f"{t}.csv", task_budgets if t in scope else None) if t in jsons else kept[t]
        for t in ids
    ]
    return write_table(out, rows)


def _last_steps(csv_path: Path, summary: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Per leaf with a curve: ``{"curve_steps": the inner steps at its last row}``."""
    if not csv_path.is_file():
        return {}
    cols = read_columns(csv_path)
    single = len(summary["leaves"]) == 1
    out = {}
    for leaf in summary["leaves"]:
        steps = cols.get("inner_steps" if single else f"{leaf}/inner_steps")
        if steps is not None and len(steps):
            out[leaf] = {"curve_steps": float(steps[-1])}
    return out
