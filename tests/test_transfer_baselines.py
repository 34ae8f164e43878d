"""benchmarks/transfer_baselines.py: the referee's accounting on a member, and a tiny end-to-end race."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, bench_script

from rein2_tiers.inner.acrobot_family import (
    ACROBOT_FAMILY_ID,
    acrobot_effective_signs,
    acrobot_heldout_members,
)
from rein2_tiers.inner.family import effective_signs, hard_heldout_members, hard_training_members

pytest.importorskip("sb3_contrib")


def _module(name: str):
    for sibling in ("race", "one_agent"):  # what the baselines script imports
        bench_script(sibling)
    return bench_script(name)


def test_referee_charges_screens_and_counts_confirmations_apart() -> None:
    tb = _module("transfer_baselines")
    kwargs = hard_heldout_members()["reversed-angle-long"]
    w = np.array(effective_signs(kwargs)) * np.array([0.0, 0.5, 10.0, 2.0])
    solver, loser = (lambda obs: (obs @ w > 0).astype(np.int64)), (lambda obs: (obs @ w < 0).astype(np.int64))
    referee = tb.MemberReferee(kwargs, seed=3, every=100)
    referee.check(100, loser)  # a failing screen: charged later, no confirmation
    lost = referee.episode_steps
    assert 0 < lost < 10 * 50 and referee.confirm_steps == 0 and referee.confirmed is None
    with pytest.raises(tb.race.Solved):
        referee.check(200, solver)
    assert referee.confirmed == 200 and referee.confirm_steps == 100 * 500
    assert referee.charged == 200 + lost + 10 * 500  # own steps + every screen, the confirmation apart
    assert referee.confirmations[-1]["score_100"] == 500.0


def test_race_member_end_to_end_and_rerun_skips(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    one_agent, tb = _module("one_agent"), _module("transfer_baselines")
    model, _, _ = one_agent.train_drppo(list(hard_training_members().values())[:3], seed=0, steps=256)
    model.save(tmp_path / "dr.zip")
    argv = ["--member", "mirror", "--kwargs", '{"force_sign": -1, "length": 0.9}', "--seeds", "5"]
    argv += ["--algos", "drppo_zero", "drppo_ft", "a2c", "--budget", "600", "--every", "300"]
    argv += ["--dr-model", str(tmp_path / "dr.zip"), "--out", str(tmp_path / "out")]
    tb.main(argv)
    files = sorted(p.relative_to(tmp_path / "out").as_posix() for p in (tmp_path / "out").glob("*/*.json"))
    custom = next(f.split("/")[0] for f in files if f.startswith("kwargs-"))
    assert len(files) == 6 and {f.split("/")[0] for f in files} == {"mirror", custom}
    for path in (tmp_path / "out").glob("*/*.json"):
        r = json.loads(path.read_text())
        assert r["seed"] == 5 and r["threshold"] == 475.0 and r["budget"] == 600
        assert r["kwargs"] in ({"force_sign": -1, "length": 0.9}, hard_heldout_members()["mirror"])
        if r["algo"] == "drppo_zero":
            assert r["env_steps_used"] == 0 and r["confirm_steps"] >= 100 * 8
        else:
            assert r["env_steps_used"] >= 600 or r["confirmed_env_steps"] is not None
            assert r["check_steps"] >= 10 * 8  # at least the first screen
    report = (tmp_path / "out" / "report.md").read_text()
    assert "| mirror | drppo_zero |" in report and f"| {custom} | a2c |" in report
    capsys.readouterr()
    tb.main(argv)
    assert capsys.readouterr().out.count("finished, skipped") == 6


ACROBOT_DR = ROOT / "benchmarks" / "results" / "one_agent_acrobot" / "acrobot" / "drppo_seed2.zip"


@pytest.mark.skipif(not ACROBOT_DR.is_file(), reason="needs the DR-PPO agent one_agent.py trains (a rerun)")
def test_an_acrobot_member_is_refereed_at_its_threshold_on_its_physics(tmp_path: Path) -> None:
    """The Acrobot family's baselines: -100 (the spec's threshold), the member's own episodes."""
    import gymnasium as gym

    tb, acro = _module("transfer_baselines"), bench_script("acrobot_controller")
    kwargs = acrobot_heldout_members()["acro-flip-spins"]  # both velocities flipped
    referee = tb.MemberReferee(kwargs, seed=3, every=100, env_id=ACROBOT_FAMILY_ID)
    assert referee.threshold == gym.spec(ACROBOT_FAMILY_ID).reward_threshold == -100.0
    referee.check(100, acro.controller())  # Acrobot-v1's solver fails on this member's signs
    assert referee.curve[-1][1] < -100 and referee.confirmations == [] and referee.checkpoint_steps > 10 * 100
    with pytest.raises(tb.race.Solved):  # the member's own (sign-adjusted) controller is confirmed
        referee.check(200, acro.controller(signs=acrobot_effective_signs(kwargs)))
    assert referee.confirmed == 200 and referee.confirmations[-1]["score_100"] >= -100
    # End to end from the CLI: a2c from scratch behind the zoo's VecNormalize, the committed DR-PPO zero-shot.
    argv = ["--member", "acro-mirror", "--algos", "a2c", "drppo_zero", "--seeds", "5", "--budget", "100"]
    tb.main([*argv, "--every", "100", "--out", str(tmp_path)])
    for algo in ("a2c", "drppo_zero"):
        r = json.loads((tmp_path / "acro-mirror" / f"{algo}_seed5.json").read_text())
        assert r["env_id"] == ACROBOT_FAMILY_ID and r["threshold"] == -100.0
        assert r["kwargs"] == acrobot_heldout_members()["acro-mirror"]
    a2c = json.loads((tmp_path / "acro-mirror" / "a2c_seed5.json").read_text())
    assert a2c["hyperparameters"]["normalize"] == {"norm_obs": True, "norm_reward": True}
    assert a2c["env_steps_used"] >= 100 and a2c["check_steps"] >= 10 * 60  # Acrobot episodes, not CartPole's
    zero = json.loads((tmp_path / "acro-mirror" / "drppo_zero_seed5.json").read_text())
    assert zero["dr_model"] == "benchmarks/results/one_agent_acrobot/acrobot/drppo_seed2.zip"
    assert zero["confirmations"][0]["score_100"] > -500  # its saved statistics read: it swings up
    with pytest.raises(SystemExit, match="no descriptor for kwargs"):
        tb.main(["--family", ACROBOT_FAMILY_ID, "--kwargs", '{"force_sign": -1}', "--out", str(tmp_path)])
