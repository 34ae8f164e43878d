"""``rein2 race --paired REF``: the ratio of medians, its bootstrap interval and the paired test."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from rein2_tiers.cli import main as rein2
from rein2_tiers.race.paired import compare, paired


def test_the_exact_sign_flip_test_and_the_interval_on_known_steps() -> None:
    b = np.array([1000.0, 2000.0, 4000.0, 8000.0])
    ratio, low, high, p = compare(b / 2, b)  # A twice as fast on every seed
    assert ratio == 0.5 and low == high == 0.5
    assert p == 2 / 16  # only the all-plus and all-minus flips are as extreme, of 2**4
    a = np.array([500.0, 4000.0, 2000.0, 16000.0])  # faster on two seeds, slower on two
    d = np.log(a) - np.log(b)
    flips = [abs(np.dot(s, d)) / 4 >= abs(d.mean()) - 1e-12 for s in itertools.product((1, -1), repeat=4)]
    assert compare(a, b)[3] == pytest.approx(np.mean(flips))


def test_an_unsolved_run_counts_at_the_budget() -> None:
    rows = [
        {
            "env": "E",
            "algo": algo,
            "seed": s,
            "budget": 100,
            "confirmed_env_steps": steps,
            "all_in_env_steps": 50,
        }
        for s, (algo, steps) in enumerate([("a", 10), ("b", None), ("a", 20), ("b", 40)])
    ]
    for r, s in zip(rows, [0, 0, 1, 1], strict=True):
        r["seed"] = s
    (confirmed, all_in) = paired(rows, "b")
    assert (confirmed.accounting, confirmed.seeds, confirmed.median_b) == ("confirmed", 2, 70.0)
    assert confirmed.ratio == pytest.approx(15 / 70) and all_in.ratio == 1.0


def test_rein2_race_paired_prints_one_line_per_accounting(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["race", "--contestants", "a2c", "ppo", "--seeds", "1", "2", "--budget", "500", "--every", "250"]
    assert rein2([*argv, "--out", str(tmp_path), "--paired", "ppo"]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if " / ppo = " in line]
    assert [line.split(":")[0] for line in lines] == ["CartPole-v1 confirmed", "CartPole-v1 all-in"]
    assert all("2 seeds, paired p = " in line for line in lines)


def test_paired_names_a_contestant_of_the_race(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["race", "--contestants", "a2c", "--seeds", "1", "--out", str(tmp_path / "r"), "--paired", "ars"]
    assert rein2(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--paired 'ars': not a contestant" in err
    assert not (tmp_path / "r").exists()


def test_from_results_reprints_a_committed_race_and_pools_seed_sets(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """``--from-results`` races nothing: from one seed set's committed results.csv it prints the very
    paired lines of that race's report; given two sets it pools their seeds."""
    folder = ROOT / "benchmarks" / "results"
    first = folder / "race_norecheck_cartpole_300"
    report = [line for line in (first / "report.md").read_text().splitlines() if " / ars = " in line]
    assert len(report) == 2
    assert rein2(["race", "--from-results", str(first / "results.csv"), "--paired", "ars"]) == 0
    printed = capsys.readouterr().out.splitlines()
    assert [line for line in printed if " / ars = " in line] == report
    both = [str(folder / f"race_norecheck_cartpole_{s}" / "results.csv") for s in (300, 400)]
    assert rein2(["race", "--from-results", *both, "--paired", "ars"]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if " / ars = " in line]
    assert len(lines) == 2 and all(", 40 seeds, paired p = " in line for line in lines)


def test_from_results_keeps_only_the_seeds_asked_for(capsys: pytest.CaptureFixture[str]) -> None:
    csv_path = str(ROOT / "benchmarks" / "results" / "race_norecheck_cartpole_300" / "results.csv")
    assert rein2(["race", "--from-results", csv_path, "--seeds", "300", "301", "302", "--paired", "ars"]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if " / ars = " in line]
    assert len(lines) == 2 and all(", 3 seeds, paired p = " in line for line in lines)
    assert rein2(["race", "--from-results", csv_path, "--seeds", "5"]) == 2
    assert "--from-results: no rows for --seeds 5 in" in capsys.readouterr().err


def test_from_results_reads_back_what_a_race_wrote(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["race", "--contestants", "a2c", "ppo", "--seeds", "1", "--budget", "500", "--every", "250"]
    assert rein2([*argv, "--out", str(tmp_path)]) == 0
    raced = capsys.readouterr().out.split("\n\n")[1]  # the table, after the per-run lines
    assert rein2(["race", "--from-results", str(tmp_path / "results.csv")]) == 0
    assert capsys.readouterr().out.strip() == raced.strip()


def test_from_results_refuses_a_seed_twice_a_missing_file_and_a_stranger(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    csv_path = str(ROOT / "benchmarks" / "results" / "race_norecheck_cartpole_300" / "results.csv")
    assert rein2(["race", "--from-results", csv_path, csv_path]) == 2
    assert "CartPole-v1 rein2_a2c_race_norecheck seed 300 is in" in capsys.readouterr().err
    assert rein2(["race", "--from-results", str(tmp_path / "none.csv")]) == 2
    assert "none.csv: cannot read it" in capsys.readouterr().err
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    assert rein2(["race", "--from-results", str(tmp_path / "other.csv")]) == 2
    assert "other.csv: not a race's results.csv" in capsys.readouterr().err
    assert rein2(["race", "--from-results", csv_path, "--paired", "ppo"]) == 2
    assert "--paired 'ppo': no such contestant" in capsys.readouterr().err
