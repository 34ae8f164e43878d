"""Numbers from a meta-step log: snapshot windows, first agents at a threshold, the downsampled CSV.

A snapshot t of width w reads the generated agents' scores in a window of meta-steps. The window
kind is a parameter: ``centred`` (the default, the paper's reading of its Table 1) is
``[t - w/2, t + w/2)``; ``trailing`` is ``(t - w, t]``, which ends at t and so never looks past it.
A new kind is one entry in ``_WINDOWS``.

A committed trial CSV holds the log in bins (``downsample``), so a window of another kind than the
trial JSON's is read from the bins whose last meta-step is inside it (``binned_window``; bins wider
than the window: the last bin before it): exact when the bins' edges fall on the window's (t and
t - w multiples of the bin width), and never past t for a trailing window. Each cell's spread over
seeds is a seeded percentile bootstrap of the mean (``bootstrap_interval``), and ``verdict`` places
the paper's figure against that interval.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np

from rein2_tiers.study.format import MAX_CSV_ROWS, read_columns

WindowKind = Literal["centred", "trailing"]

# kind -> (t, w) -> (lo, hi, mask of the meta-steps inside)
_Window = Callable[[float, float, np.ndarray], tuple[float, float, np.ndarray]]
_WINDOWS: dict[str, _Window] = {
    "centred": lambda t, w, m: (t - w / 2, t + w / 2, (m >= t - w / 2) & (m < t + w / 2)),
    "trailing": lambda t, w, m: (t - w, t, (m > t - w) & (m <= t)),
}
WINDOW_KINDS: tuple[str, ...] = tuple(_WINDOWS)
WINDOW_TEXT = {"centred": "[t - w/2, t + w/2)", "trailing": "(t - w, t]"}  # for the reports


def window_mask(
    meta: np.ndarray, t: float, width: float, kind: str = "centred"
) -> tuple[float, float, np.ndarray]:
    """(lo, hi, mask): the bounds of snapshot ``t``'s window of ``kind`` and the rows inside it."""
    return _WINDOWS[kind](t, width, meta)


def binned_window(
    last_meta: np.ndarray, values: np.ndarray, t: float, width: float, kind: str = "trailing"
) -> tuple[float | None, int, bool]:
    """(mean, meta-steps covered, inside) of a window read from a binned log (a trial CSV).

    ``last_meta`` is each bin's last meta-step (a bin starts after the previous one's). A bin counts
    when its last meta-step is inside the window: for ``trailing``, the bins that end at or before t
    and after t - w, so nothing after t is read (the first bin may start a few steps before t - w).
    When no bin ends inside (bins wider than the window), the last bin that ends before the window
    is read instead and ``inside`` is False. Bins are weighted by the meta-steps they hold.
    """
    last = np.asarray(last_meta, dtype=float)
    size = np.diff(np.concatenate([[0.0], last]))  # meta-steps count from 1
    vals = np.asarray(values, dtype=float)
    lo, _, in_window = _WINDOWS[kind](t, width, last)
    inside = in_window & np.isfinite(vals)
    if inside.any():
        return float(np.average(vals[inside], weights=size[inside])), int(size[inside].sum()), True
    before = np.flatnonzero((last <= lo) & np.isfinite(vals))
    if before.size == 0:
        return None, 0, False
    return float(vals[before[-1]]), int(size[before[-1]]), False


BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 0


def bootstrap_interval(
    values: Sequence[float],
    level: float = 0.95,
    resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean: ``resamples`` resamples with replacement, seeded."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        raise ValueError("a bootstrap interval needs at least one value")
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, size=(resamples, x.size))].mean(axis=1)
    tail = (1 - level) / 2 * 100
    lo, hi = np.percentile(means, [tail, 100 - tail])
    return float(lo), float(hi)


def verdict(interval: tuple[float, float], paper: float) -> str:
    """Our cell against the paper's: "above" (the whole interval beats it), "below", or inside.

    Higher is better for every Table 1 env (CartPole, Acrobot and MountainCar returns alike); a paper
    figure on an edge of the interval is inside it.
    """
    lo, hi = interval
    if paper < lo:
        return "above"
    if paper > hi:
        return "below"
    return "inside the interval"


def _first_at(
    meta: np.ndarray, inner: np.ndarray, values: np.ndarray, threshold: float
) -> dict[str, int] | None:
    hits = np.flatnonzero(values >= threshold)
    if hits.size == 0:
        return None
    return {"meta_step": int(meta[hits[0]]), "inner_steps": int(inner[hits[0]])}


def _num(x: float) -> float | None:
    return None if x is None or not np.isfinite(x) else float(x)


def snapshot(
    cols: dict[str, np.ndarray], leaf: str, t: int, width: int, kind: str = "centred"
) -> dict[str, Any]:
    """One snapshot of one leaf: mean generated score in the window, best and inner steps by t."""
    meta, inner = cols["meta_step"], cols["inner_steps"]
    score, best = cols[f"{leaf}/score"], cols[f"{leaf}/best"]
    lo, hi, mask = window_mask(meta, t, width, kind)
    at = np.flatnonzero(meta <= t)
    reached = at.size > 0 and meta[-1] >= t
    return {
        "meta_step": int(t),
        "window": [lo, hi],
        "rows": int(mask.sum()),
        "score": _num(float(np.nanmean(score[mask]))) if mask.any() else None,
        "inner_steps": int(inner[at[-1]]) if reached else None,
        "best": _num(float(best[at[-1]])) if reached else None,
    }


def summarise_leaf(
    cols: dict[str, np.ndarray],
    leaf: str,
    snapshots: Iterable[int],
    window: int,
    threshold: float | None,
    kind: str = "centred",
) -> dict[str, Any]:
    """The snapshot values of one leaf and the first agents at the solve threshold."""
    meta, inner = cols["meta_step"], cols["inner_steps"]
    score, best = cols[f"{leaf}/score"], cols[f"{leaf}/best"]
    snaps = [snapshot(cols, leaf, t, window, kind) for t in snapshots]
    first = None
    own = cols.get(f"{leaf}/inner_steps", inner)
    if threshold is not None:
        first = {
            "generated": _first_at(meta, own, score, threshold),
            "best": _first_at(meta, own, best, threshold),
        }
    quarter = max(1, len(meta) // 4)
    quarters = {
        "first": _num(float(np.nanmean(score[:quarter]))) if len(meta) else None,
        "last": _num(float(np.nanmean(score[-quarter:]))) if len(meta) else None,
    }
    return {
        "solve_threshold": threshold,
        "snapshots": snaps,
        "first_solved": first,  # inner_steps here: the leaf's own (its subtree's), not the run's
        "quarters": quarters,  # mean generated score over the first / last quarter of the run
        "leaf_inner_steps": int(own[-1]) if len(meta) else 0,
    }


def downsample(
    cols: dict[str, np.ndarray], leaves: Sequence[str], roots: Sequence[str], middles: Sequence[str] = ()
) -> str:
    """The meta-step log in at most MAX_CSV_ROWS bins: meta_step, inner_steps, score, best, reward.

    Bin means of score and reward; the last meta_step, inner_steps and best of each bin. With several
    leaves or roots the columns are ``<leaf>/score``, ``<leaf>/best``, ``<root>/reward``.
    """
    n = len(cols["meta_step"])
    bins = np.array_split(np.arange(n), min(n, MAX_CSV_ROWS)) if n else []
    spec: list[tuple[str, str, bool]] = [
        ("meta_step", "meta_step", False),
        ("inner_steps", "inner_steps", False),
    ]
    for leaf in leaves:
        pre = "" if len(leaves) == 1 else f"{leaf}/"
        spec += [(f"{pre}score", f"{leaf}/score", True), (f"{pre}best", f"{leaf}/best", False)]
        if len(leaves) > 1:  # a factory: each leaf's own inner steps (the x axis of a fair comparison)
            spec.append((f"{leaf}/inner_steps", f"{leaf}/inner_steps", False))
    for root in roots:
        spec.append(("reward" if len(roots) == 1 else f"{root}/reward", f"{root}/reward", True))
    for node in middles:
        spec.append((f"{node}/reward", f"{node}/reward", True))
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([name for name, _, _ in spec])
    for b in bins:
        row = []
        for name, src, mean in spec:
            col = cols.get(src, np.full(n, np.nan))[b]
            value = float(np.nanmean(col)) if mean and np.isfinite(col).any() else float(col[-1])
            row.append(
                str(int(value)) if name.endswith("inner_steps") or name == "meta_step" else f"{value:.6g}"
            )
        writer.writerow(row)
    return out.getvalue()


def mean_within(steps: np.ndarray, score: np.ndarray, budget: float) -> float:
    """Mean generated score over the rows logged before the leaf had used ``budget`` inner steps."""
    mask = steps <= budget
    return float(np.mean(score[mask])) if mask.any() else float("nan")


def csv_window(
    summary: dict[str, Any], csv_path: Path, leaf: str, index: int, kind: str
) -> tuple[float | None, str]:
    """(value, mark) of a trial's snapshot ``index`` in a window of ``kind``, read from its CSV's bins:
    "*" when bins end inside the window, "†" when they are wider (the last bin before it); no CSV:
    (None, "")."""
    if not csv_path.is_file():
        return None, ""
    entry = summary["leaves"][leaf]["snapshots"][index]
    cols = read_columns(csv_path)
    column = "score" if len(summary["leaves"]) == 1 else f"{leaf}/score"
    if not cols or column not in cols:
        return None, "*"
    value, _, inside = binned_window(
        cols["meta_step"], cols[column], entry["meta_step"], summary["window"], kind
    )
    return value, "*" if inside else "†"
