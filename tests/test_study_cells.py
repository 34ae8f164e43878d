"""Table 1 cells: the bootstrap interval, the verdict at its edges, windows read from a trial CSV's bins."""

from __future__ import annotations

import csv
import io
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from rein2_tiers.cli import main as rein2
from rein2_tiers.study import cells, metrics, record


def test_a_known_sample_gives_its_known_interval() -> None:
    """Resamples of [0, 1] have mean 0, 0.5 or 1 with chances 1/4, 1/2, 1/4: the 95 % interval is [0, 1]."""
    assert metrics.bootstrap_interval([0.0, 1.0]) == (0.0, 1.0)
    assert metrics.bootstrap_interval([0.0, 1.0], level=0.4) == (0.5, 0.5)  # the 30th and 70th percentiles
    assert metrics.bootstrap_interval([500.0] * 10) == (500.0, 500.0)
    x = np.random.default_rng(1).normal(100.0, 10.0, size=400)
    lo, hi = metrics.bootstrap_interval(x)
    half = 1.96 * x.std() / np.sqrt(x.size)  # the normal interval of the mean, which it approaches
    assert lo == pytest.approx(x.mean() - half, abs=0.1) and hi == pytest.approx(x.mean() + half, abs=0.1)
    assert metrics.bootstrap_interval(x) == (lo, hi)  # seeded: the same every time
    assert metrics.bootstrap_interval(x, seed=1) != (lo, hi)
    with pytest.raises(ValueError, match="at least one"):
        metrics.bootstrap_interval([])


@pytest.mark.parametrize(
    ("paper", "word"),
    [
        (9.99, "above"),
        (10.0, "inside the interval"),  # an edge is inside
        (15.0, "inside the interval"),
        (20.0, "inside the interval"),
        (20.01, "below"),
    ],
)
def test_the_verdict_at_the_interval_edges(paper: float, word: str) -> None:
    assert metrics.verdict((10.0, 20.0), paper) == word


def test_the_verdict_on_negative_returns_is_higher_is_better() -> None:
    assert metrics.verdict((-120.0, -100.0), -140.87) == "above"  # MountainCar: -110 beats -140
    assert metrics.verdict((-120.0, -100.0), -94.05) == "below"


def _binned(meta: np.ndarray, score: np.ndarray) -> dict[str, np.ndarray]:
    cols = {"meta_step": meta, "inner_steps": meta, "inner/score": score, "inner/best": score}
    rows = list(csv.DictReader(io.StringIO(metrics.downsample(cols, ["inner"], []))))
    return {k: np.array([float(r[k]) for r in rows]) for k in ("meta_step", "score")}


def test_a_trailing_window_read_from_aligned_bins_is_exact() -> None:
    """2 500 meta-steps in 500 bins of 5: (25, 75] is bins 6-15, the same mean as the full log's."""
    meta = np.arange(1, 2501, dtype=float)
    score = np.sqrt(meta)
    b = _binned(meta, score)
    full = {"meta_step": meta, "inner_steps": meta, "inner/score": score, "inner/best": score}
    for t in (75, 1000, 2500):
        exact = metrics.snapshot(full, "inner", t, 50, "trailing")["score"]
        value, covered, inside = metrics.binned_window(b["meta_step"], b["score"], t, 50, "trailing")
        assert covered == 50 and inside and value == pytest.approx(exact, rel=1e-5)


def test_a_trailing_window_from_uneven_bins_never_reads_past_t() -> None:
    """2 512 meta-steps (bins of 6 then 5): the bins that end in (t - w, t] and nothing after t."""
    meta = np.arange(1, 2513, dtype=float)
    score = np.where(meta > 75, 1e6, meta)  # a look-ahead would see the jump
    b = _binned(meta, score)
    value, covered, inside = metrics.binned_window(b["meta_step"], b["score"], 75, 50, "trailing")
    assert value is not None and value < 76 and 44 <= covered <= 56 and inside
    centred = metrics.binned_window(b["meta_step"], b["score"], 75, 50, "centred")[0]
    assert centred is not None and centred > 1e5  # the centred window does read past t


def test_bins_wider_than_the_window_give_the_last_bin_before_it() -> None:
    """150 000 meta-steps in bins of 300 (MountainCar): at 70 000, (69 950, 70 000] holds no bin's end."""
    last = np.arange(300, 150_001, 300, dtype=float)
    score = last.copy()  # each bin's value: its last meta-step
    assert metrics.binned_window(last, score, 70_000, 50, "trailing") == (69_900.0, 300, False)
    assert metrics.binned_window(last, score, 150_000, 50, "trailing") == (150_000.0, 300, True)
    assert metrics.binned_window(last, score, 250, 50, "trailing") == (None, 0, False)  # no bin before


def _copy_committed_trials(name: str, tmp_path: Path) -> Path:
    """A committed study's trials.csv, copied under ``tmp_path`` (its results folder there)."""
    src, dst = ROOT / "benchmarks" / "results" / name, tmp_path / name
    dst.mkdir()
    shutil.copy(src / record.TABLE, dst)
    return dst


def _column(dst: Path, trial: str, column: str) -> float:
    """One committed cell of a trial's row, as the table wrote it (the trailing one: from its curve)."""
    with open(dst / record.TABLE) as f:
        row = next(r for r in csv.DictReader(f) if r["trial"] == trial)
    return float(row[column])


def test_the_report_leads_with_trailing_cells_and_their_verdicts(tmp_path: Path) -> None:
    """A committed centred study: its trailing cells as its table read them from the curves (``*``),
    the centred ones as the JSON held them."""
    name = "cp_a2c_early"
    dst = _copy_committed_trials(name, tmp_path)
    assert (
        rein2(
            [
                "study",
                "report",
                str(ROOT / "benchmarks" / "studies" / f"{name}.yaml"),
                "--results",
                str(tmp_path),
            ]
        )
        == 0
    )
    report = (dst / "report.md").read_text()
    ids = [f"cartpole_a2c_dqn_linear_best-base-s{s}" for s in (0, 1, 2)]
    trailing, centred = [], []
    for trial in ids:
        centred.append(_column(dst, trial, "inner/score@75"))
        trailing.append(_column(dst, trial, "inner/trailing@75"))
    lo, hi = metrics.bootstrap_interval(trailing)
    text, paper, word = cells.cell(trailing, 66.76)  # the paper's A2C row (the JSON: CartPole-v1/A2C)
    assert text == f"{np.mean(trailing):.1f} [{lo:.1f}, {hi:.1f}]"
    row = f"| base | 75 | 3 | {text}* | {paper} | {word} | {np.mean(centred):.1f} |"
    assert row in report, report
    assert report.index("score (t - w, t]") < report.index("| variant | seeds |")


def test_a_trailing_trial_json_is_read_as_is_and_the_centred_figure_from_its_csv(tmp_path: Path) -> None:
    meta = np.arange(1, 201, dtype=float)
    cols = {"meta_step": meta, "inner_steps": meta, "inner/score": meta, "inner/best": meta}
    (tmp_path / "t.csv").write_text(metrics.downsample(cols, ["inner"], []))
    snap = {"meta_step": 100, "score": 123.0}  # not the log's: shows which one is read
    summary = {"window": 50, "window_kind": "trailing", "leaves": {"inner": {"snapshots": [snap]}}}
    assert cells.seed_value(summary, tmp_path / "t.csv", "inner", 0, "trailing") == (123.0, "")
    centred, mark = cells.seed_value(summary, tmp_path / "t.csv", "inner", 0, "centred")
    assert centred == pytest.approx(np.mean(np.arange(75, 125))) and mark == "*"


def test_the_cells_picture_shows_the_reports_numbers(tmp_path: Path) -> None:
    """``rein2 study plot`` draws cells.png from the very per-seed values the report's cells use."""
    import matplotlib.image

    from rein2_tiers.study.api import open_study
    from rein2_tiers.study.cells_plot import cell_rows

    name = "cp_a2c_early"
    dst = _copy_committed_trials(name, tmp_path)
    study_file = str(ROOT / "benchmarks" / "studies" / f"{name}.yaml")
    assert rein2(["study", "plot", study_file, "--results", str(tmp_path)]) == 0
    height, width, _ = matplotlib.image.imread(dst / "cells.png").shape
    assert height > 200 and width > 600

    s = open_study(study_file, tmp_path)
    finished = {t.id: record.load_summary(s.out, t.id) for t in s.trials}
    rows = cell_rows(s.study, s.trials, finished, s.out)
    labels = [r.label for r in rows]
    assert labels[0] == "cartpole_a2c_dqn_linear_best [base] (n=3)"
    assert labels[-1] == "cartpole_a2c_dqn_linear_best_2500 (n=3)"  # one variant: no bracket
    assert [len(r.cells) for r in rows] == [2] * 5 + [3]
    trailing = []
    for seed in (0, 1, 2):
        trailing.append(_column(dst, f"cartpole_a2c_dqn_linear_best-base-s{seed}", "inner/trailing@75"))
    t, values, paper = rows[0].cells[0]
    assert (t, paper) == (75, 66.76)
    assert values == pytest.approx(trailing)
