"""benchmarks/race.py end to end on a tiny budget: per-run files, the report, and a rerun that skips."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, bench_script

pytest.importorskip("sb3_contrib")
pytest.importorskip("cma")


def _race():
    return bench_script("race")


def test_race_writes_results_and_rerun_skips(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    race = _race()
    argv = ["--env", "CartPole-v1", "--algos", "a2c", "cmaes", "cmaes_linear", "--seeds", "10"]
    argv += ["--budget", "1000", "--every", "500", "--out", str(tmp_path)]
    race.main(argv)
    for algo in ("a2c", "cmaes", "cmaes_linear"):
        result = json.loads((tmp_path / "CartPole-v1" / f"{algo}_seed10.json").read_text())
        assert result["budget"] == 1000 and result["algo"] == algo and result["wall_seconds"] >= 0
        assert result["env_steps_used"] >= 1000 or result["confirmed_env_steps"] is not None
        with open(tmp_path / "CartPole-v1" / f"{algo}_seed10.csv") as f:
            rows = list(csv.DictReader(f))
        assert list(rows[0]) == ["env_steps", "score"]
        steps = [int(r["env_steps"]) for r in rows]
        assert steps == sorted(steps) and steps[0] >= 500
    assert json.loads((tmp_path / "CartPole-v1" / "cmaes_seed10.json").read_text())["n_weights"] == 4610
    assert json.loads((tmp_path / "CartPole-v1" / "cmaes_linear_seed10.json").read_text())["n_weights"] == 10
    report = (tmp_path / "report.md").read_text()
    assert (
        "## CartPole-v1" in report
        and "| a2c |" in report
        and "| cmaes |" in report
        and "| cmaes_linear |" in report
    )
    capsys.readouterr()
    before = {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*.json")}
    race.main(argv)
    assert "0 runs to do, 3 finished ones skipped" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*.json")} == before


def test_numpy_forward_matches_sb3_q_net() -> None:
    import gymnasium as gym
    import numpy as np
    import torch
    from stable_baselines3 import DQN

    race = _race()
    model = DQN("MlpPolicy", gym.make("Acrobot-v1"), seed=3, device="cpu")
    params = [p.detach().numpy() for p in model.q_net.parameters()]
    act = race.NumpyQNet([p.shape for p in params]).policy(np.concatenate([p.ravel() for p in params]))
    obs = np.random.default_rng(0).normal(size=(64, 6)).astype(np.float32)
    expected = model.q_net(torch.as_tensor(obs)).argmax(dim=1).numpy()
    assert (act(obs) == expected).all() and sum(p.size for p in params) == 4803


def test_rein2_races_on_the_same_clock(tmp_path: Path) -> None:
    """REIN-2 stops at the budget of inner steps, like every baseline, and is charged every inner step
    its run plays: the screening episodes and the re-checks of new bests; the referee's steps apart."""
    import yaml

    race = _race()
    bundled = race.rein2_config("rein2_a2c", "CartPole-v1")
    assert bundled == ROOT / "configs" / "cartpole_a2c_dqn_linear_best.yaml"
    variant = yaml.safe_load(bundled.read_text())
    variant["evaluation"].update(episodes=3, recheck_episodes=2)
    config = tmp_path / "n3.yaml"
    config.write_text(yaml.safe_dump(variant))
    argv = ["--env", "CartPole-v1", "--algos", "n3", "--seeds", "10", "--budget", "3000", "--every", "1000"]
    race.main([*argv, "--out", str(tmp_path), "--rein2-config", f"n3={config}"])
    result = json.loads((tmp_path / "CartPole-v1" / "n3_seed10.json").read_text())
    assert result["hyperparameters"]["config"] == str(config.resolve())
    assert 3000 <= result["env_steps_used"] < 3000 + (3 + 2) * 500  # at most one meta-step past the budget
    assert result["confirmed_env_steps"] is None and len(result["confirmations"]) == 0
    # the first agent is always re-checked (2 episodes of 8 steps or more); the rest is screening
    assert result["recheck_env_steps"] >= 2 * 8
    assert result["screen_env_steps"] + result["recheck_env_steps"] == result["env_steps_used"]
    assert result["referee_check_steps"] >= 3 * 10 * 8 and result["referee_confirm_steps"] == 0
    with open(tmp_path / "CartPole-v1" / "n3_seed10.csv") as f:
        steps = [int(r["env_steps"]) for r in csv.DictReader(f)]
    assert steps and steps == sorted(steps) and steps[0] >= 1000
    assert "| n3 | 0/1 |" in (tmp_path / "report.md").read_text()


def test_referee_counts_its_own_steps() -> None:
    """The referee's checkpoint and confirmation episodes are counted apart, step for step."""
    race = _race()
    referee = race.Referee("CartPole-v1", 0, every=100)
    referee.threshold = 0.0  # every checkpoint is a hit: a confirmation follows
    with pytest.raises(race.Solved):
        referee.check(100, lambda obs: np.zeros(len(obs), dtype=int))  # always push left: ~8-10 steps
    assert 10 * 8 <= referee.checkpoint_steps <= 10 * 12 and 100 * 8 <= referee.confirmation_steps <= 100 * 12
    assert referee.confirmed == 100 and referee.first_hit == 100
