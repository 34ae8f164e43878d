"""``rein2 race --paired REF``: the ratio of medians, its bootstrap interval and the paired test."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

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
