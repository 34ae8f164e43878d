"""``rein2 race`` end to end on tiny budgets: per-seed files, results.csv, the table, a rerun that skips."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT

from rein2_tiers.cli import main as rein2
from rein2_tiers.race.referee import Referee, Solved
from rein2_tiers.race.task import resolve_task

pytest.importorskip("sb3_contrib")
pytest.importorskip("cma")


def test_race_writes_results_and_rerun_skips(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["race", "--env", "CartPole-v1", "--contestants", "a2c", "cmaes", "cmaes_linear", "--seeds", "10"]
    argv += ["--budget", "1000", "--every", "500", "--out", str(tmp_path)]
    assert rein2(argv) == 0
    printed = capsys.readouterr().out
    assert "CartPole-v1 (threshold 475, budget 1000, checks every 500)" in printed
    for algo in ("a2c", "cmaes", "cmaes_linear"):
        result = json.loads((tmp_path / "CartPole-v1" / f"{algo}_seed10.json").read_text())
        assert result["budget"] == 1000 and result["algo"] == algo and result["wall_seconds"] >= 0
        assert result["env_steps_used"] >= 1000 or result["confirmed_env_steps"] is not None
        with open(tmp_path / "CartPole-v1" / f"{algo}_seed10.csv") as f:
            rows = list(csv.DictReader(f))
        assert list(rows[0]) == ["env_steps", "score"]
        steps = [int(r["env_steps"]) for r in rows]
        assert steps == sorted(steps) and steps[0] >= 500
        assert any(line.startswith(f"{algo} ") and " 1/1 " not in line for line in printed.splitlines())
    assert json.loads((tmp_path / "CartPole-v1" / "cmaes_seed10.json").read_text())["n_weights"] == 4610
    assert json.loads((tmp_path / "CartPole-v1" / "cmaes_linear_seed10.json").read_text())["n_weights"] == 10
    with open(tmp_path / "results.csv") as f:
        table = list(csv.DictReader(f))
    assert [(r["algo"], r["seed"], r["budget"]) for r in table] == [
        ("a2c", "10", "1000"), ("cmaes", "10", "1000"), ("cmaes_linear", "10", "1000"),
    ]  # fmt: skip
    before = {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*.json")}
    assert rein2(argv) == 0
    assert capsys.readouterr().out.count("finished, skipped") == 3
    assert {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*.json")} == before
    # another contestant into the same folder: its row joins the table, the others stay
    assert rein2([*argv[:4], "dqn", *argv[7:]]) == 0
    with open(tmp_path / "results.csv") as f:
        assert [r["algo"] for r in csv.DictReader(f)] == ["a2c", "cmaes", "cmaes_linear", "dqn"]


def test_rein2_races_on_the_same_clock(tmp_path: Path) -> None:
    """REIN-2 stops at the budget of inner steps, like every baseline, and is charged every inner step
    its run plays: the screening episodes and the re-checks of new bests; the referee's steps apart."""
    variant = yaml.safe_load((ROOT / "configs" / "cartpole_a2c_dqn_linear_best.yaml").read_text())
    variant["evaluation"].update(episodes=3, recheck_episodes=2)
    config = tmp_path / "n3.yaml"
    config.write_text(yaml.safe_dump(variant))
    argv = [
        "race",
        "--contestants",
        f"n3=rein2:{config}",
        "--seeds",
        "10",
        "--budget",
        "3000",
        "--every",
        "1000",
    ]
    assert rein2([*argv, "--out", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "CartPole-v1" / "n3_seed10.json").read_text())
    assert result["hyperparameters"]["config"] == str(config)
    assert 3000 <= result["env_steps_used"] < 3000 + (3 + 2) * 500  # at most one meta-step past the budget
    assert result["confirmed_env_steps"] is None and len(result["confirmations"]) == 0
    # the first agent is always re-checked (2 episodes of 8 steps or more); the rest is screening
    assert result["recheck_env_steps"] >= 2 * 8
    assert result["screen_env_steps"] + result["recheck_env_steps"] == result["env_steps_used"]
    assert result["check_steps"] >= 3 * 10 * 8 and result["confirm_steps"] == 0


def test_rein2_without_recheck_and_with_a_handover_screen(tmp_path: Path) -> None:
    """``recheck_episodes: 0`` charges no re-check; once the referee has turned a hand-over down, a hit
    first plays ``handover_episodes`` fresh episodes of REIN-2's own, charged to it."""
    variant = yaml.safe_load((ROOT / "configs" / "cartpole_a2c_dqn_linear_race_norecheck.yaml").read_text())
    assert variant["evaluation"]["recheck_episodes"] == 0
    variant["evaluation"]["handover_episodes"] = 4
    config = tmp_path / "h4.yaml"
    config.write_text(yaml.safe_dump(variant))
    argv = [
        "race",
        "--contestants",
        f"h4=rein2:{config}",
        "--seeds",
        "0",
        "--budget",
        "6000",
        "--every",
        "500",
    ]
    assert rein2([*argv, "--out", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "CartPole-v1" / "h4_seed0.json").read_text())
    assert result["recheck_env_steps"] == 0
    assert result["confirmations"] and result["confirmations"][0]["score_100"] < 475  # turned down
    assert result["handover_env_steps"] >= 4 * 8 and result["withheld_hits"] >= 1
    assert result["screen_env_steps"] + result["handover_env_steps"] == result["env_steps_used"]


def test_rein2_of_a_deep_leaf_on_a_family_member(tmp_path: Path) -> None:
    """Any two-tier config: the paper's [64, 64] leaf, moved onto a CartPole family member."""
    data = yaml.safe_load((ROOT / "configs" / "cartpole_ppo_dqn.yaml").read_text())
    config = tmp_path / "deep.yaml"
    config.write_text(yaml.safe_dump(data))
    argv = ["race", "--env", "mirror", "--contestants", f"rein2:{config}", "--seeds", "3"]
    assert rein2([*argv, "--budget", "1500", "--every", "500", "--out", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "mirror" / "rein2_deep_seed3.json").read_text())
    assert result["env_id"] == "CartPoleFamily-v0" and result["member"] == "mirror"
    assert result["env_steps_used"] >= 1500 or result["confirmed_env_steps"] is not None
    assert result["check_steps"] >= 10 * 8  # the referee scored the best agent on the member


def test_referee_counts_its_own_steps() -> None:
    """The referee's checkpoint and confirmation episodes are counted apart, step for step."""
    referee = Referee(resolve_task("CartPole-v1"), 0, every=100)
    referee.threshold = 0.0  # every checkpoint is a hit: a confirmation follows
    with pytest.raises(Solved):
        referee.check(100, lambda obs: np.zeros(len(obs), dtype=int))  # always push left: ~8-10 steps
    assert 10 * 8 <= referee.check_steps <= 10 * 12 and 100 * 8 <= referee.confirm_steps <= 100 * 12
    assert referee.confirmed == 100 and referee.first_hit == 100


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--contestants", "sarsa"], "contestant 'sarsa': choose from ppo, a2c"),
        (["--contestants", "rein2:nope.yaml"], "no config file 'nope.yaml'"),
        (["--env", "NoSuchEnv-v9"], "neither a gymnasium env id nor a family member"),
        (["--env", "CartPoleFamily-v0", "--kwargs", '{"telepathy": 1}'], "no descriptor for kwargs"),
        (["--kwargs", "[1]"], "want a JSON object"),
        (["--budget", "0"], "--budget: Input should be greater than 0"),
        (["--contestants", "ppo", "ppo"], "a name twice"),
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], match: str
) -> None:
    out = tmp_path / "out"
    assert rein2(["race", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1 and not out.exists()


def test_one_break_even_and_median_for_every_report() -> None:
    """Unsolved counts at the budget in a mean and as slowest in a median; nothing saved never pays."""
    from rein2_tiers.evaluation.accounting import break_even, capped, median_steps

    assert capped(None, 1000) == 1000 and capped(1500, 1000) == 1000 and capped(300, 1000) == 300
    assert (
        median_steps([None, 5, 7]) == 7 and median_steps([None, None, 5]) is None and median_steps([]) is None
    )
    assert break_even(1000.0, [100, None], [600, 700], budget=1000) == (100.0, 10.0)
    saved, tasks = break_even(1000.0, [600], [100], budget=1000)
    assert saved == -500.0 and tasks == float("inf")
