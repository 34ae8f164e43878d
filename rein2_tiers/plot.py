"""Learning curves of runs and study trials: ``rein2 plot RUN_OR_TRIAL... -o FILE.png``.

Two panels: the generated agents' score (solid) and the best-so-far agent (dashed) against
meta-steps, and the same against inner-environment steps consumed (log scale). Inputs are run
directories (their ``meta_steps/progress.csv``), study trial CSVs (``<trial>.csv`` from
``rein2 study``, read by :mod:`rein2_tiers.study.format`; its ``<trial>.json`` beside it names the
config and variant) or a study's
results folder (all its trials). Inputs whose
names differ only by a trailing ``-s<seed>`` (study trials) or ``_<n>`` (``rein2 train``'s numbered
runs) form one group: its mean over seeds, with a min-max (or ± std) band. Long logs are averaged
into at most 500 bins, then smoothed by a moving average.

Options: the paper's Table 1 cells as markers (``paper=["CartPole-v1/PPO"]``); baseline curves from
CSVs with an ``env_steps`` (or ``steps``) and a ``score`` column, optionally ``seed`` (mean and band
over seeds) and ``algo`` (one curve per algo), drawn on the inner-steps panel.

matplotlib is imported only when a plot is drawn (Agg backend); nothing here imports torch or SB3.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rein2_tiers.errors import ConfigError
from rein2_tiers.paper_values import PAPER_TABLE1, paper_key, paper_keys, solve_threshold
from rein2_tiers.study.format import leaf_envs, read_columns, read_json, read_rows, trial_csvs, trial_group

MAX_POINTS = 500
FORMATS = (".png", ".svg", ".pdf")


@dataclass
class Curve:
    """One leaf's log of one run: x axes and the generated / best scores, binned."""

    group: str
    source: str
    meta_steps: np.ndarray
    inner_steps: np.ndarray
    score: np.ndarray
    best: np.ndarray
    env_id: str | None = None
    leaf: str = ""  # the leaf's node id when the log has several leaves


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    cols = read_columns(path)
    if not cols:
        raise ConfigError(str(path), "the CSV has no rows")
    return cols


def _bin(x: np.ndarray, n: int, mean: bool) -> np.ndarray:
    if len(x) <= n:
        return x
    parts = np.array_split(x, n)
    return np.array([np.nanmean(p) if mean else p[-1] for p in parts])


def _group_name(name: str) -> str:
    return re.sub(r"(-s\d+|_\d+)$", "", name)


def _curves_from_table(
    cols: dict[str, np.ndarray], path: Path, group: str, envs: dict[str, str]
) -> list[Curve]:
    if "meta_step" not in cols or "inner_steps" not in cols:
        raise ConfigError(str(path), "not a meta-step log: it needs meta_step and inner_steps columns")
    leaves = [k[: -len("/score")] for k in cols if k.endswith("/score")]
    if "score" in cols:
        leaves = [""]
    if not leaves:
        raise ConfigError(str(path), "no score column (score or <leaf>/score)")
    order = np.argsort(cols["meta_step"], kind="stable")
    curves = []
    for leaf in leaves:
        pre = f"{leaf}/" if leaf else ""
        best = cols.get(f"{pre}best", np.full(len(order), np.nan))
        env = envs.get(leaf) if leaf else (next(iter(envs.values())) if len(envs) == 1 else None)
        curves.append(
            Curve(
                group=f"{group} / {leaf}" if leaf and len(leaves) > 1 else group,
                source=str(path),
                meta_steps=_bin(cols["meta_step"][order], MAX_POINTS, mean=False),
                # A factory's leaf against the steps of its own subtree (a two-tier log has them equal).
                inner_steps=_bin(
                    cols.get(f"{leaf}/inner_steps", cols["inner_steps"])[order], MAX_POINTS, mean=False
                ),
                score=_bin(cols[f"{pre}score"][order], MAX_POINTS, mean=True),
                best=_bin(best[order], MAX_POINTS, mean=False),
                env_id=env,
                leaf=leaf,
            )
        )
    return curves


def load_curves(path: str | Path) -> list[Curve]:
    """The curves of a run directory or a study trial CSV (one per leaf)."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(str(path), "no such run directory or file")
    if path.is_dir():
        log = path / "meta_steps" / "progress.csv"
        if not log.is_file():
            raise ConfigError(str(path), "not a run directory: no meta_steps/progress.csv in it")
        result = read_json(path / "result.json")
        return _curves_from_table(_read_csv(log), path, _group_name(path.name), leaf_envs(result))
    if path.suffix != ".csv":
        raise ConfigError(str(path), f"unknown input {path.suffix!r}: give a run directory or a .csv")
    meta = read_json(path.with_suffix(".json"))
    group = trial_group(meta) or _group_name(path.stem)
    return _curves_from_table(_read_csv(path), path, group, leaf_envs(meta))


def _expand(inputs: Sequence[str | Path]) -> list[Path]:
    """A study's results folder (trial CSVs with their JSONs, no progress.csv) stands for its trials."""
    out: list[Path] = []
    for item in map(Path, inputs):
        trials = trial_csvs(item) if item.is_dir() else []
        if trials and not (item / "meta_steps" / "progress.csv").is_file():
            out += trials
        else:
            out.append(item)
    return out


def _smooth(y: np.ndarray, k: int) -> np.ndarray:
    if k <= 1 or len(y) < 2:
        return y
    k = min(k, len(y))
    valid = np.isfinite(y)
    kernel = np.ones(k)
    num = np.convolve(np.where(valid, y, 0.0), kernel, mode="same")
    den = np.convolve(valid.astype(float), kernel, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.maximum(den, 1), np.nan)


def _on_grid(
    xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], log: bool, step: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Each (x, y) on one grid (NaN outside its own x range; ``step``: the last value, for best-so-far)."""
    lo = min(float(np.nanmin(x)) for x in xs)
    hi = max(float(np.nanmax(x)) for x in xs)
    if log:
        grid = np.geomspace(max(lo, 1.0), max(hi, lo + 1.0, 2.0), MAX_POINTS)
    else:
        grid = np.linspace(lo, hi, MAX_POINTS)
    out = np.full((len(xs), len(grid)), np.nan)
    for i, (x, y) in enumerate(zip(xs, ys, strict=True)):
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() == 0:
            continue
        inside = (grid >= x[ok][0]) & (grid <= x[ok][-1])
        if step:
            out[i, inside] = y[ok][np.searchsorted(x[ok], grid[inside], side="right") - 1]
        else:
            out[i, inside] = np.interp(grid[inside], x[ok], y[ok])
    return grid, out


def _common(grid: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """The grid columns where every curve has data, and whether some curve goes on past them.

    A mean over the curves that happen to remain would jump where a seed ends (a short seed
    leaving drops or lifts it): so a group's mean and band stop at its shortest curve.
    """
    every = np.isfinite(ys).all(axis=0)
    beyond = bool(np.isfinite(ys).any(axis=0)[~every].any()) and bool(every.any())
    return grid[every], ys[:, every], beyond


def _band(
    ax: Any, grid: np.ndarray, ys: np.ndarray, color: Any, band: str, style: str, label: str | None
) -> bool:
    """The mean (and, of several curves, the band) where every curve has data; True if one ends
    before another (a tick marks where the shortest ends)."""
    grid, ys, beyond = _common(grid, ys)
    if grid.size == 0:
        return False
    mean = ys.mean(axis=0)
    if band == "std":
        sd = ys.std(axis=0)
        lo, hi = mean - sd, mean + sd
    else:
        lo, hi = ys.min(axis=0), ys.max(axis=0)
    ax.plot(grid, mean, style, color=color, label=label, linewidth=1.4)
    if len(ys) > 1 and style == "-":
        ax.fill_between(grid, lo, hi, color=color, alpha=0.18, linewidth=0)
    if beyond:
        ax.plot(grid[-1:], mean[-1:], "|", color=color, markersize=14, markeredgewidth=2)
    return beyond


def _thresholds(ax: Any, envs: set[str]) -> bool:
    """A dotted line per solve threshold, labelled with its value and env(s); True if any."""
    by_value: dict[float, list[str]] = {}
    for env_id in sorted(envs):
        threshold = solve_threshold(env_id)
        if threshold is not None:
            by_value.setdefault(threshold, []).append(env_id)
    for value, names in by_value.items():
        ax.axhline(value, color="grey", linestyle=":", linewidth=1)
        ax.annotate(
            f"solved: {value:g} ({', '.join(names)})", xy=(0.99, value), xycoords=("axes fraction", "data"),
            ha="right", va="bottom", fontsize=7, color="dimgrey",
        )  # fmt: skip
    return bool(by_value)


def load_baseline(path: str | Path) -> dict[str, tuple[list[np.ndarray], list[np.ndarray]]]:
    """A baseline CSV: algo (or the file's stem) -> per-seed (env_steps, score) arrays."""
    path = Path(path)
    if path.suffix != ".csv" or not path.is_file():
        raise ConfigError(str(path), "no such baseline CSV" if path.suffix == ".csv" else "not a .csv file")
    rows = read_rows(path)
    if not rows:
        raise ConfigError(str(path), "the baseline CSV has no rows")
    xkey = next((k for k in ("env_steps", "steps", "timesteps") if k in rows[0]), None)
    ykey = next((k for k in ("score", "mean_reward", "reward") if k in rows[0]), None)
    if xkey is None or ykey is None:
        raise ConfigError(str(path), f"a baseline CSV needs env_steps and score columns, got {list(rows[0])}")
    runs: dict[tuple[str, str], list[tuple[float, float]]] = {}
    for line, r in enumerate(rows, start=2):
        key = (r.get("algo") or path.stem, r.get("seed") or "0")
        try:
            runs.setdefault(key, []).append((float(r[xkey]), float(r[ykey])))
        except (TypeError, ValueError):
            raise ConfigError(str(path), f"line {line}: {xkey} and {ykey} must be numbers") from None
    out: dict[str, tuple[list[np.ndarray], list[np.ndarray]]] = {}
    for (algo, _), points in runs.items():
        arr = np.array(sorted(points))
        xs, ys = out.setdefault(algo, ([], []))
        xs.append(arr[:, 0])
        ys.append(arr[:, 1])
    return out


def plot(inputs: Sequence[str | Path], output: str | Path, **options: Any) -> Path:
    """Draw the curves of ``inputs`` (grouped over seeds) into ``output`` (.png, .svg or .pdf);
    ``options``: those of :func:`figure`."""
    output = Path(output)
    if output.suffix.lower() not in FORMATS:
        raise ConfigError("-o", f"unknown output format {output.suffix!r}: use one of {', '.join(FORMATS)}")
    fig = figure(inputs, **options)
    import matplotlib.pyplot as plt

    output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(output, dpi=110)
    plt.close(fig)
    return output


def figure(
    inputs: Sequence[str | Path],
    *,
    paper: Sequence[str] = (),
    baselines: Sequence[str | Path] = (),
    band: str = "minmax",
    smooth: int | None = None,
    title: str | None = None,
    leaves: Sequence[str] = (),
) -> Any:
    """The plot of ``inputs`` as a matplotlib Figure (Agg), e.g. to show in a notebook or restyle.

    ``leaves``: of a log with several leaves (a factory), draw only these; a one-leaf log always.
    """
    if band not in ("minmax", "std"):
        raise ConfigError("--band", f"unknown band {band!r}: minmax or std")
    if not inputs:
        raise ConfigError("inputs", "give at least one run directory or trial CSV")
    cells = []
    for text in paper:
        key = paper_key(text)
        if key is None:
            raise ConfigError("--paper", f"unknown cell {text!r}; one of {', '.join(paper_keys())}")
        cells.append(key)
    groups: dict[str, list[Curve]] = {}
    for item in _expand(inputs):
        curves = load_curves(item)
        for curve in curves:
            if leaves and len(curves) > 1 and curve.leaf not in leaves:
                continue
            groups.setdefault(curve.group, []).append(curve)
    if not groups:
        raise ConfigError("--leaf", f"no input has a leaf named {' or '.join(leaves)}")
    base = {str(p): load_baseline(p) for p in baselines}
    import matplotlib

    matplotlib.use("Agg")
    return _figure(groups, cells, base, band, smooth, title)


def _figure(
    groups: dict[str, list[Curve]],
    cells: list[tuple[str, str]],
    base: dict[str, dict[str, tuple[list[np.ndarray], list[np.ndarray]]]],
    band: str,
    smooth: int | None,
    title: str | None,
) -> Any:
    """The two panels (a matplotlib Figure); ``plot`` saves it."""
    import matplotlib.pyplot as plt

    fig, (ax_meta, ax_inner) = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    envs: set[str] = set()
    cut = False
    for i, (name, curves) in enumerate(groups.items()):
        color = colors[i % len(colors)]
        k = smooth if smooth is not None else max(1, max(len(c.score) for c in curves) // 50)
        n = f" (n={len(curves)})" if len(curves) > 1 else ""
        for ax, xkey, log in ((ax_meta, "meta_steps", False), (ax_inner, "inner_steps", True)):
            xs = [getattr(c, xkey) for c in curves]
            grid, ys = _on_grid(xs, [_smooth(c.score, k) for c in curves], log)
            cut |= _band(ax, grid, ys, color, band, "-", f"{name}{n}")
            grid, ys = _on_grid(xs, [c.best for c in curves], log, step=True)
            cut |= _band(ax, grid, ys, color, band, "--", None)
        envs.update(c.env_id for c in curves if c.env_id)
    x_max = max(float(np.nanmax(c.meta_steps)) for curves in groups.values() for c in curves)
    for env_id, algo in cells:
        values = PAPER_TABLE1[(env_id, algo)]
        inside = [t for t in values if t <= x_max]  # a 2 500-step cell must not stretch a short run's axis
        beyond = [t for t in values if t > x_max]
        later = f" (beyond this run: @ {', '.join(map(str, beyond))})" if beyond else ""
        ax_meta.plot(
            inside, [values[t] for t in inside], "D", markersize=7, markeredgecolor="black",
            label=f"paper REIN-2 ({algo} + DQN), {env_id}{later}",
        )  # fmt: skip
        envs.add(env_id)
    for j, (src, algos) in enumerate(base.items()):
        for m, (algo, (bx, by)) in enumerate(algos.items()):
            color = colors[(len(groups) + j + m) % len(colors)]
            grid, arr = _on_grid(bx, by, log=True)
            n = f" (n={len(bx)})" if len(bx) > 1 else ""
            cut |= _band(ax_inner, grid, arr, color, band, "-", f"{algo}{n} [{Path(src).name}]")
    solved = _thresholds(ax_meta, envs) | _thresholds(ax_inner, envs)
    ax_meta.set_xlabel("meta-steps")
    ax_inner.set_xlabel("inner-environment steps consumed")
    ax_inner.set_xscale("log")
    for ax in (ax_meta, ax_inner):
        ax.set_ylabel("score (solid: generated agent, dashed: best so far)")
        ax.grid(alpha=0.3)
    ax_meta.legend(fontsize=8, loc="best")
    if base:
        ax_inner.legend(fontsize=8, loc="best")
    fig.suptitle(title or _caption(groups, base, band, solved, cut), fontsize=10)
    return fig


def _caption(groups: dict[str, list[Curve]], base: dict[str, Any], band: str, solved: bool, cut: bool) -> str:
    """What the marks mean, only those this figure has: the band of several seeds, the ticks
    where the shortest of them ends, the solve thresholds."""
    several = any(len(c) > 1 for c in groups.values()) or any(
        len(bx) > 1 for algos in base.values() for bx, _ in algos.values()
    )
    parts = []
    if several:
        parts.append(f"band: {'min-max' if band == 'minmax' else '± std'} over seeds")
        parts.append("mean and band where every seed has data" + (" (|: the shortest ends)" if cut else ""))
    if solved:
        parts.append("dotted: solve threshold")
    return ", ".join(parts)
