"""The exploration trials of docs/record/table1.md: one config, dotted overrides and a seed per JSON.

The tuning-seed ablations were run with this before ``rein2 study`` existed; their JSONs, in
``benchmarks/results/exploration/``, record the command that made each (under this script's old
path, ``benchmarks/results/exploration/explore.py``: the arguments are the same). ``summarize``
rebuilds that folder's ``summary.md`` from the JSONs.

``benchmarks/exploration.py`` is the command (``run`` one trial, ``summarize`` the folder).
"""

from __future__ import annotations

import collections
import csv
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
import yaml

from rein2_tiers.config import parse_config
from rein2_tiers.run import train
from rein2_tiers.study.overrides import apply_override

RESULTS = Path("benchmarks/results/exploration")  # a checkout's, relative to the working directory

WINDOW = 50


def snapshots(rows: list[dict[str, str]], leaf: str, points: list[int]) -> dict[int, dict[str, float]]:
    """Mean generated-agent score over meta-steps (t - 25, t + 25], and inner steps used by t."""
    scores = np.array([float(r[f"{leaf}/score"]) for r in rows])
    inner = [int(r["inner_steps"]) for r in rows]
    steps = np.array([int(r["meta_step"]) for r in rows])
    out = {}
    for t in points:
        if len(steps) and steps[-1] >= t:
            sel = (steps > t - WINDOW // 2) & (steps <= t + WINDOW // 2)
            out[t] = {"mean": float(scores[sel].mean()), "inner_steps": inner[int(np.searchsorted(steps, t))]}
    return out


def explore(
    config: str,
    seed: int,
    steps: int,
    name: str,
    sets: list[str],
    points: list[int],
    out: str,
    command: str,
) -> dict[str, object]:
    """One trial -> ``<out>/<name>-s<seed>.json`` (``command``: the line recorded as its maker)."""
    torch.set_num_threads(1)
    data = yaml.safe_load(Path(config).read_text())
    overrides = {}
    for item in sets:
        key, raw = item.split("=", 1)
        overrides[key] = yaml.safe_load(raw)
        apply_override(data, key, overrides[key])
    data["seed"] = seed
    data["train"].update(
        meta_steps=steps, progress_bar=False, log_formats=["csv"], checkpoint_every=max(steps, 250)
    )
    cfg = parse_config(data)
    leaf = cfg.hierarchy.nodes[-1].id
    start, error, rows, prepared, inner_steps = time.time(), None, [], None, None
    with tempfile.TemporaryDirectory() as runs:
        try:
            result = train(cfg, out_dir=runs)
            with open(result.run_dir / "meta_steps" / "progress.csv") as f:
                rows = list(csv.DictReader(f))
            prepared = {"mean": result.leaves[leaf].mean, "std": result.leaves[leaf].std}
            inner_steps = result.inner_steps
        except Exception as err:  # a run that dies is a result too
            error = f"{type(err).__name__}: {err}"[:500]
    scores = [float(r[f"{leaf}/score"]) for r in rows]
    summary = {
        "command": command,
        "name": name,
        "config": config,
        "seed": seed,
        "overrides": overrides,
        "meta_steps": steps,
        "wall_s": round(time.time() - start, 1),
        "error": error,
        "snapshots": snapshots(rows, leaf, points),
        "last_quarter_mean": float(np.mean(scores[-len(scores) // 4 :])) if scores else None,
        "prepared": prepared,
        "inner_steps": inner_steps,
    }
    Path(out).mkdir(parents=True, exist_ok=True)
    (Path(out) / f"{name}-s{seed}.json").write_text(json.dumps(summary, indent=1))
    return summary


def summarize(folder: Path = RESULTS) -> str:
    """The markdown table of the exploration trials in ``folder`` (one JSON per trial and seed).

    Per trial: the mean generated-agent score in a 50-meta-step window around each snapshot, the
    prepared agent's 100-episode score, and the error if the run died.
    """
    groups: dict[str, list[dict]] = collections.defaultdict(list)
    for path in sorted(folder.glob("*.json")):
        trial = json.loads(path.read_text())
        groups[trial["name"]].append(trial)
    snaps = sorted({int(s) for trials in groups.values() for t in trials for s in t["snapshots"]})
    head = " | ".join(f"score @ {s}" for s in snaps)
    lines = [f"| trial | overrides | seeds | {head} | prepared (100 ep.) | errors |"]
    lines.append("|---|---|---|" + "---|" * len(snaps) + "---|---|")
    for name, trials in groups.items():
        trials.sort(key=lambda t: t["seed"])
        cells = []
        for snap in map(str, snaps):
            values = [t["snapshots"][snap]["mean"] for t in trials if snap in t["snapshots"]]
            mean = f" (**{sum(values) / len(values):.0f}**)" if values else ""
            cells.append(" / ".join(f"{v:.0f}" for v in values) + mean)
        prepared = " / ".join(f"{t['prepared']['mean']:.0f}" if t["prepared"] else "died" for t in trials)
        overrides = ", ".join(f"`{k.split('.')[-1]}={v}`" for k, v in trials[0]["overrides"].items()) or "—"
        errors = "; ".join(sorted({t["error"].split(":")[0] for t in trials if t["error"]}))
        seeds = ",".join(str(t["seed"]) for t in trials)
        lines.append(
            f"| {name} | {overrides} | {seeds} | " + " | ".join(cells) + f" | {prepared} | {errors} |"
        )
    return "\n".join(lines)
