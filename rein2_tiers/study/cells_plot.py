"""``<study>/cells.png``: the report's Table 1 cells as one picture, read by t (no look-ahead).

One panel per snapshot, one row per (config[, variant][, leaf]); each row shows the per-seed values,
their mean with its 95 % bootstrap interval (coloured by the verdict) and the paper's figure, so a
reader sees at a glance which cells are above, inside or below the paper and how wide the seeds spread.
It reads exactly the numbers of ``report.md``'s cells table (``cells.seed_values``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rein2_tiers.paper_values import PAPER_TABLE1, paper_key
from rein2_tiers.study.cells import seed_values
from rein2_tiers.study.metrics import bootstrap_interval, verdict
from rein2_tiers.study.schema import StudyFile
from rein2_tiers.study.trials import Trial

COLOURS = {"above": "tab:green", "inside the interval": "tab:gray", "below": "tab:red", "-": "black"}


@dataclass(frozen=True)
class CellRow:
    """One row of the picture: a label and, per snapshot, (t, per-seed values, paper's figure)."""

    label: str
    cells: tuple[tuple[int, tuple[float, ...], float | None], ...]


def cell_rows(
    study: StudyFile, trials: Sequence[Trial], finished: dict[str, dict[str, Any]], out: Path
) -> list[CellRow]:
    """Every (trials entry, variant, leaf) with a finished trial, in the study file's order."""
    rows = []
    for g, group in enumerate(study.trials):
        members = [t for t in trials if t.group == g]
        if not members:
            continue
        first = members[0]
        key = paper_key(first.paper) if first.paper else None
        paper = PAPER_TABLE1.get(key) if key else None
        many_variants = len(group.variants) > 1
        for variant in group.variants:
            done = [t for t in members if t.variant == variant and t.id in finished]
            if not done:
                continue
            for leaf in first.leaves:
                label = first.label + (f" [{variant}]" if many_variants else "")
                label += f" / {leaf}" if len(first.leaves) > 1 else ""
                label += f" (n={len(done)})"
                cells = []
                for i, t in enumerate(first.snapshots):
                    values, _ = seed_values(done, finished, out, leaf, i, "trailing")
                    kept = tuple(float(v) for v in values if v is not None)
                    cells.append((t, kept, paper.get(t) if paper else None))
                rows.append(CellRow(label, tuple(cells)))
    return rows


def plot_cells(rows: Sequence[CellRow], path: Path, title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns = max(len(r.cells) for r in rows)
    fig, axes = plt.subplots(
        1, columns, figsize=(4.2 * columns, 0.55 * len(rows) + 1.6), sharey=True, squeeze=False
    )
    for k, ax in enumerate(axes[0]):
        times = sorted({r.cells[k][0] for r in rows if k < len(r.cells)})
        ax.set_title("t = " + " / ".join(f"{t:,}" for t in times), fontsize=10)
        for y, row in enumerate(rows):
            if k >= len(row.cells):
                continue
            _, values, paper = row.cells[k]
            if not values:
                continue
            ax.scatter(values, [y] * len(values), s=10, color="tab:blue", alpha=0.35, linewidths=0)
            mean = float(np.mean(values))
            lo, hi = bootstrap_interval(list(values))
            word = verdict((lo, hi), paper) if paper is not None and len(values) > 1 else "-"
            ax.errorbar(
                mean, y, xerr=[[mean - lo], [hi - mean]], fmt="o", color=COLOURS[word], capsize=3, ms=5
            )
            if paper is not None:
                ax.scatter([paper], [y], marker="D", s=36, facecolors="none", edgecolors="tab:red", zorder=3)
        ax.set_xlabel("score, window (t - w, t]")
        ax.grid(axis="x", alpha=0.3)
    axes[0][0].set_yticks(range(len(rows)), [r.label for r in rows], fontsize=8)
    axes[0][0].invert_yaxis()
    handles = [
        plt.Line2D([], [], ls="", marker="o", color=COLOURS["above"], label="mean, 95 % CI: above the paper"),
        plt.Line2D(
            [], [], ls="", marker="o", color=COLOURS["inside the interval"], label="paper inside the CI"
        ),
        plt.Line2D([], [], ls="", marker="o", color=COLOURS["below"], label="below the paper"),
        plt.Line2D([], [], ls="", marker="D", mfc="none", color="tab:red", label="paper's Table 1 cell"),
        plt.Line2D([], [], ls="", marker="o", color="tab:blue", alpha=0.35, ms=4, label="one seed"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0.07, 1, 0.95))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_cells_plot(
    study: StudyFile, trials: Sequence[Trial], finished: dict[str, dict[str, Any]], out: Path
) -> Path | None:
    """``out/cells.png`` if any trials entry has a finished trial, else nothing."""
    rows = cell_rows(study, trials, finished, out)
    if not rows:
        return None
    return plot_cells(rows, out / "cells.png", f"{study.name}: Table 1 cells read by t")
