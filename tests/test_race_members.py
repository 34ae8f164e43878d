"""``rein2 race`` on task-family members: the referee's accounting there, DR-PPO, Acrobot's threshold."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from rein2_tiers.cli import main as rein2
from rein2_tiers.inner.acrobot_family import ACROBOT_FAMILY_ID, acrobot_heldout_members
from rein2_tiers.inner.family import effective_signs, hard_heldout_members, hard_training_members
from rein2_tiers.race.dr import train_drppo
from rein2_tiers.race.referee import Referee, Solved
from rein2_tiers.race.task import resolve_task

pytest.importorskip("sb3_contrib")


def test_referee_charges_screens_and_counts_confirmations_apart() -> None:
    task = resolve_task("reversed-angle-long")
    w = np.array(effective_signs(dict(task.kwargs))) * np.array([0.0, 0.5, 10.0, 2.0])
    solver, loser = (lambda obs: (obs @ w > 0).astype(np.int64)), (lambda obs: (obs @ w < 0).astype(np.int64))
    referee = Referee(task, seed=3, every=100)
    referee.check(100, loser)  # a failing screen: no confirmation
    lost = referee.check_steps
    assert 0 < lost < 10 * 50 and referee.confirm_steps == 0 and referee.confirmed is None
    with pytest.raises(Solved):
        referee.check(200, solver)
    assert referee.confirmed == 200 and referee.confirm_steps == 100 * 500
    assert referee.check_steps == lost + 10 * 500 and referee.confirmations[-1]["score_100"] == 500.0


def test_member_race_end_to_end_and_rerun_skips(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model, _, _ = train_drppo(
        list(hard_training_members().values())[:3], "CartPoleFamily-v0", seed=0, steps=256
    )
    model.save(tmp_path / "dr.zip")
    argv = ["race", "--env", "mirror", "--seeds", "5", "--contestants", "drppo_zero", "drppo_ft", "a2c"]
    argv += [
        "--budget",
        "600",
        "--every",
        "300",
        "--dr-model",
        str(tmp_path / "dr.zip"),
        "--out",
        str(tmp_path / "o"),
    ]
    assert rein2(argv) == 0
    kwargs = '{"force_sign": -1, "length": 0.9}'
    custom = [
        "race",
        "--env",
        "CartPoleFamily-v0",
        "--kwargs",
        kwargs,
        "--seeds",
        "5",
        "--contestants",
        "a2c",
    ]
    assert rein2([*custom, "--budget", "600", "--every", "300", "--out", str(tmp_path / "o")]) == 0
    files = sorted(p.relative_to(tmp_path / "o").as_posix() for p in (tmp_path / "o").glob("*/*.json"))
    assert len(files) == 4 and files[0].startswith("kwargs-") and files[1:] == [
        "mirror/a2c_seed5.json", "mirror/drppo_ft_seed5.json", "mirror/drppo_zero_seed5.json",
    ]  # fmt: skip
    for path in (tmp_path / "o").glob("*/*.json"):
        r = json.loads(path.read_text())
        assert r["seed"] == 5 and r["threshold"] == 475.0 and r["budget"] == 600
        assert r["kwargs"] in ({"force_sign": -1, "length": 0.9}, hard_heldout_members()["mirror"])
        if r["algo"] == "drppo_zero":
            assert r["env_steps_used"] == 0 and r["confirm_steps"] >= 100 * 8
        else:
            assert r["env_steps_used"] >= 600 or r["confirmed_env_steps"] is not None
            assert r["check_steps"] >= 10 * 8  # at least the first screen
    capsys.readouterr()
    assert rein2(argv) == 0
    assert capsys.readouterr().out.count("finished, skipped") == 3


def test_an_acrobot_member_is_refereed_at_its_threshold_on_its_physics(tmp_path: Path) -> None:
    """The Acrobot family's baselines: -100 (the spec's threshold), the member's own episodes."""
    task = resolve_task("acro-mirror")
    assert task.threshold == gym.spec(ACROBOT_FAMILY_ID).reward_threshold == -100.0
    assert task.zoo_env == "Acrobot-v1" and task.kwargs == acrobot_heldout_members()["acro-mirror"]
    argv = ["race", "--env", "acro-mirror", "--contestants", "a2c", "--seeds", "5", "--budget", "100"]
    assert rein2([*argv, "--every", "100", "--out", str(tmp_path)]) == 0
    a2c = json.loads((tmp_path / "acro-mirror" / "a2c_seed5.json").read_text())
    assert a2c["env_id"] == ACROBOT_FAMILY_ID and a2c["threshold"] == -100.0
    assert a2c["hyperparameters"]["normalize"] == {"norm_obs": True, "norm_reward": True}
    assert a2c["env_steps_used"] >= 100 and a2c["check_steps"] >= 10 * 60  # Acrobot episodes, not CartPole's


def test_drppo_needs_a_member_and_a_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert rein2(["race", "--contestants", "drppo_zero", "--dr-model", str(tmp_path / "none.zip")]) == 2
    assert "no DR-PPO model at" in capsys.readouterr().err
    assert rein2(["race", "--contestants", "drppo_zero", "--env", "CartPole-v1", "--out", str(tmp_path)]) == 2
    assert "drppo contestants race on family members; 'CartPole-v1' is not one" in capsys.readouterr().err
    argv = ["race", "--contestants", "drppo_zero", "--env", "mc-flip-both", "--out", str(tmp_path)]
    assert rein2(argv) == 2
    assert "no default DR-PPO model for MountainCarFamily-v0" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # nothing written
