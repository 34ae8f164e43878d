"""The trial files on disk: ``<trial>.json`` (the summary) and ``<trial>.csv`` (the downsampled log).

One reader for everyone who reads them (the study's report, ``rein2 plot``, the factory report):
numpy, csv and json only, so ``rein2 plot`` stays free of torch. A study's results folder holds
one JSON + CSV per finished trial; the JSON is written last, so its presence means "finished".
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from rein2_tiers.config.load import read_limited
from rein2_tiers.errors import ConfigError

MAX_CSV_ROWS = 500
SIDECAR = "study_trial.json"  # in a run directory: the meta_steps the study last asked of it


def _number(text: str | None) -> float:
    try:
        return float(text) if text else np.nan
    except ValueError:
        return np.nan


def read_rows(path: Path) -> list[dict[str, str]]:
    """A CSV's rows; a file that is not a regular file, not UTF-8 or not CSV is a ``ConfigError``."""
    try:
        if not path.is_file():
            raise ConfigError(str(path), "cannot read: not a regular file")
        with open(path, newline="", encoding="utf-8") as f:
            return list(csv.DictReader(f))
    except OSError as err:
        raise ConfigError(str(path), f"cannot read: {err.strerror}") from None
    except UnicodeDecodeError as err:
        raise ConfigError(
            str(path), f"not a CSV: not UTF-8 text (byte 0x{err.object[err.start]:02x})"
        ) from None
    except csv.Error as err:  # e.g. a field larger than the csv module's limit (128 kB)
        raise ConfigError(str(path), f"not a CSV: {err}") from None


def read_columns(path: Path, sort_by: str | None = None) -> dict[str, np.ndarray]:
    """A CSV as float columns (blank or non-numeric cells are NaN); {} when it has no rows."""
    rows = read_rows(path)
    if not rows:
        return {}
    cols = {k: np.array([_number(r.get(k)) for r in rows]) for k in rows[0] if k is not None}
    if sort_by is None:
        return cols
    order = np.argsort(cols[sort_by], kind="stable")
    return {k: v[order] for k, v in cols.items()}


def read_progress(path: Path) -> dict[str, np.ndarray]:
    """A run's ``meta_steps/progress.csv`` as float columns, sorted by meta_step."""
    return read_columns(path, sort_by="meta_step")


MAX_JSON_BYTES = 64 << 20
"""Largest trial or result JSON read (real ones are a few kB)."""


def read_json(path: Path) -> dict[str, Any]:
    """A JSON mapping, or {} when the file is missing, broken, not a mapping or not a regular file."""
    try:
        data = json.loads(read_limited(path, MAX_JSON_BYTES, "file"))
    except (ConfigError, ValueError, RecursionError):
        return {}
    return data if isinstance(data, dict) else {}


def trial_csvs(folder: Path) -> list[Path]:
    """The trial CSVs of a study's results folder (each with its JSON beside it), sorted."""
    return sorted(c for c in folder.glob("*.csv") if c.with_suffix(".json").is_file())


def trial_group(summary: dict[str, Any]) -> str | None:
    """``<label>-<variant>``: what a trial's seeds share, from its JSON (None if it is no trial JSON)."""
    if "label" in summary and "variant" in summary:
        return f"{summary['label']}-{summary['variant']}"
    return None


def leaf_envs(summary: dict[str, Any]) -> dict[str, str]:
    """leaf -> env id from a trial JSON (or a run's result.json)."""
    leaves = summary.get("leaves", {})
    if not isinstance(leaves, dict):
        return {}
    return {k: str(v["env_id"]) for k, v in leaves.items() if isinstance(v, dict) and "env_id" in v}


def leaf_curve(path: Path, leaf: str, single: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(the leaf's own inner steps, generated score, best) from a trial CSV."""
    cols = read_columns(path)
    pre = "" if single else f"{leaf}/"
    steps = cols["inner_steps" if single else f"{leaf}/inner_steps"]
    return steps, cols[f"{pre}score"], cols[f"{pre}best"]


def write_trial(out: Path, summary: dict[str, Any], csv_text: str) -> None:
    """Write one finished trial's CSV, then its JSON (atomically, last: it marks the trial finished)."""
    trial = summary["trial"]
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{trial}.csv").write_text(csv_text)
    tmp = out / f"{trial}.json.tmp"
    tmp.write_text(json.dumps(summary, indent=1) + "\n")
    tmp.replace(out / f"{trial}.json")


def task_name(entry: dict[str, Any]) -> str:
    """A leaf's task: env id plus its kwargs, e.g. ``CartPoleFamily-v0 length=0.75``."""
    kwargs = entry.get("env_kwargs") or {}
    return " ".join(
        [
            entry["env_id"],
            *(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in sorted(kwargs.items())),
        ]
    )
