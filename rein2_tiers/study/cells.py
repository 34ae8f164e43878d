"""The Table 1 cells of a study's report: no look-ahead first, a 95 % bootstrap interval, a verdict.

Each cell is the mean over seeds of the generated agents' score in the trailing window
``(t - w, t]`` (it ends at t, as the paper's snapshot does), with its seeded percentile bootstrap
interval, the paper's figure and where that figure falls against the interval. The centred window
``[t - w/2, t + w/2)`` (it reads w/2 meta-steps past t) stays as a second column. Whichever of the
two the trial JSON does not hold is read from the trial CSV's bins (``metrics.binned_window``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rein2_tiers.study.metrics import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    WINDOW_TEXT,
    bootstrap_interval,
    csv_window,
    verdict,
)
from rein2_tiers.study.record import curve_value
from rein2_tiers.study.trials import Trial

LEGEND = (
    f"Table 1 cells. Score (t - w, t]: mean over seeds of the generated agents' score in the window "
    f"that ends at snapshot t (no look-ahead), with a 95 % percentile bootstrap interval of the mean "
    f"({BOOTSTRAP_RESAMPLES:,} resamples, numpy seed {BOOTSTRAP_SEED}); verdict: the cell is above the "
    f"paper's figure (the whole interval is), below it, or the figure is inside the interval (no "
    f"verdict on one seed). Centred [t - w/2, t + w/2): the same mean over a window that reads w/2 "
    f"meta-steps past t, for comparison only. A window the trial JSON does not hold is read from its "
    f"CSV: the bins whose last meta-step is inside the window (marked *), or where the bins are wider "
    f"than the window, the last bin that ends before it (marked †: MountainCar's 150 000-step CSVs hold "
    f"bins of 300 meta-steps); - where no bin ends before the window."
)


def seed_value(
    summary: dict[str, Any], csv_path: Path, leaf: str, index: int, kind: str
) -> tuple[float | None, str]:
    """(value, mark) of one seed's snapshot ``index`` in a window of ``kind``.

    From the JSON (mark "") if it holds that kind, else as a ``trials.csv`` row kept it, else from
    the CSV's bins: "*" when bins end inside the window, "†" when the bins are wider than it (the
    last bin before the window).
    """
    entry = summary["leaves"][leaf]["snapshots"][index]
    if summary.get("window_kind", "centred") == kind:
        return entry["score"], ""
    kept = curve_value(summary, leaf, index, kind)  # a trials.csv row: read from the CSV when recorded
    return kept if kept is not None else csv_window(summary, csv_path, leaf, index, kind)


def _mark(marks: Sequence[str]) -> str:
    return "†" if "†" in marks else ("*" if "*" in marks else "")


def seed_values(
    rows: Sequence[Trial], finished: dict[str, dict[str, Any]], out: Path, leaf: str, index: int, kind: str
) -> tuple[list[float | None], str]:
    """Per-seed values of snapshot ``index`` in a window of ``kind``, and the mark of how they were read."""
    pairs = [seed_value(finished[r.id], out / f"{r.id}.csv", leaf, index, kind) for r in rows]
    return [v for v, _ in pairs], _mark([m for _, m in pairs])


def cell(values: Sequence[float | None], paper: float | None) -> tuple[str, str, str]:
    """(mean [lo, hi], paper, verdict) of one cell's per-seed values."""
    vals = [v for v in values if v is not None]
    if not vals:
        return "-", "-" if paper is None else f"{paper:g}", "-"
    lo, hi = bootstrap_interval(vals)
    text = f"{np.mean(vals):.1f} [{lo:.1f}, {hi:.1f}]"
    if len(vals) < len(values):
        text += f" (n={len(vals)})"
    if paper is None:
        return text, "-", "-"
    return text, f"{paper:g}", verdict((lo, hi), paper) if len(vals) > 1 else "-"


def cells_table(
    members: Sequence[Trial],
    variants: Sequence[str],
    finished: dict[str, dict[str, Any]],
    out: Path,
    paper: dict[int, float] | None,
) -> list[str]:
    """The markdown rows of one trials entry: one row per (variant[, leaf], snapshot)."""
    first = members[0]
    head = [
        "variant",
        "t",
        "seeds",
        f"score {WINDOW_TEXT['trailing']} [95 % CI]",
        "paper",
        "verdict",
        f"centred {WINDOW_TEXT['centred']}",
        "per seed (t - w, t]",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for variant in variants:
        rows = [t for t in members if t.variant == variant and t.id in finished]
        if not rows:
            continue
        for leaf in first.leaves:
            label = variant if len(first.leaves) == 1 else f"{variant} / {leaf}"
            for i, t in enumerate(first.snapshots):
                read = {
                    kind: seed_values(rows, finished, out, leaf, i, kind) for kind in ("trailing", "centred")
                }
                per = {kind: values for kind, (values, _) in read.items()}
                mark = {kind: m for kind, (_, m) in read.items()}
                score, paper_text, word = cell(per["trailing"], paper.get(t) if paper else None)
                centred = [v for v in per["centred"] if v is not None]
                seeds = ", ".join(f"{v:.1f}" if v is not None else "-" for v in per["trailing"])
                lines.append(
                    "| "
                    + " | ".join(
                        [
                            label,
                            str(t),
                            str(len(rows)),
                            score + mark["trailing"],
                            paper_text,
                            word,
                            (f"{np.mean(centred):.1f}" if centred else "-") + mark["centred"],
                            seeds,
                        ]
                    )
                    + " |"
                )
    lines.append("")
    return lines
