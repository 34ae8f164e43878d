"""rein2 generate / export-top: a bundled top's agent for a new task, loaded and fine-tuned by SB3 alone."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from conftest import ROOT

from rein2_tiers import cli, generate
from rein2_tiers.inner.family import hard_heldout_members
from rein2_tiers.study.outputs import read_outputs
from rein2_tiers.transfer.top_file import BUNDLED, bundled_names, read_top, write_top

TASK = {"force_sign": -1, "length": 0.9}


def test_the_bundled_tops_are_small_plain_files() -> None:
    assert bundled_names() == ["acrobot-equivariant", "acrobot-family", "cartpole-family"]
    files = [f for name in bundled_names() for f in (BUNDLED / name).iterdir()]
    assert sum(f.stat().st_size for f in files) <= 2 * 2**20
    for name in bundled_names():
        with np.load(BUNDLED / name / "top.npz", allow_pickle=False) as arrays:  # no pickle inside
            assert all(arrays[k].dtype != object for k in arrays.files)


def test_the_bundled_cartpole_top_names_its_study_top_and_round_trips(tmp_path: Path) -> None:
    bundled = read_top("cartpole-family")
    assert bundled.record["source"].endswith("transfer_heldout/probe/models/seed13.zip")
    write_top(bundled, tmp_path / "again")  # export-top's format, read back: the same tensors
    again = read_top(tmp_path / "again")
    assert again.cfg == bundled.cfg
    for part in ("policy",):
        a, b = bundled.parameters[part], again.parameters[part]
        assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    a, b = bundled.parameters["policy.optimizer"], again.parameters["policy.optimizer"]  # for the repair
    assert all(np.array_equal(a["state"][i][k], b["state"][i][k]) for i in a["state"] for k in a["state"][i])


def test_generate_cli_end_to_end_the_zip_loads_scores_and_fine_tunes_in_plain_sb3(tmp_path: Path) -> None:
    out = tmp_path / "agent.zip"
    task = f"CartPoleFamily-v0:{json.dumps(TASK)}"
    argv = [
        sys.executable,
        "-m",
        "rein2_tiers.cli",
        "generate",
        "cartpole-family",
        "--task",
        task,
        "-o",
        str(out),
    ]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "a confirmed solver" in done.stdout and "inner steps spent" in done.stdout
    # SB3 alone (no rein2_tiers import needed to load): DQN.load, evaluate_policy, learn.
    script = f"""
import gymnasium as gym, numpy as np
from stable_baselines3 import DQN
from stable_baselines3.common.evaluation import evaluate_policy
import rein2_tiers.inner.family as fam
env = gym.wrappers.TimeLimit(fam.CartPoleFamilyEnv(**{TASK!r}), 500)
model = DQN.load({str(out)!r}, env=env, device="cpu")
mean, _ = evaluate_policy(model, env, n_eval_episodes=5, deterministic=True)
before = model.q_net.state_dict()["q_net.0.weight"].clone()
model.learn(300)
after = model.q_net.state_dict()["q_net.0.weight"]
print(mean, model.exploration_initial_eps, model.buffer_size, bool((before != after).any()))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    mean, eps, buffer, changed = run.stdout.split()
    assert float(mean) >= 475 and float(eps) == 0.05 and int(buffer) > 1 and changed == "True"


def test_generate_api_adapts_after_a_failed_zero_shot_and_agrees_with_the_race(tmp_path: Path) -> None:
    member = hard_heldout_members()["reversed-angle-long"]  # the top's zero-shot agent fails it
    result = generate("cartpole-family", member, out=tmp_path / "a.zip", seed=13, budget=20_000)
    # The committed record of the adaptive race with the same top (held-out seed 13), member and seed.
    records = read_outputs(ROOT / "benchmarks" / "results" / "transfer_heldout")
    race = records["race_adapt/k200_sm1_scr2_b20000_fb/reversed-angle-long_seed13.json"]
    assert result.zero_shot_score == pytest.approx(race["zero_shot_score"], abs=0.005)
    assert result.zero_shot_score < result.threshold
    expected = (race["how"], race["charged"], race["steps"] is not None)
    assert (result.how, result.inner_steps, result.solved) == expected
    assert result.score == race["confirmations"][-1] and len(result.seeds) == 100
    assert result.inner_steps <= result.budget and (tmp_path / "a.zip").is_file()
    # The zip is the agent that was confirmed: replayed in gymnasium on its first confirmation seeds.
    from stable_baselines3 import DQN

    model = DQN.load(tmp_path / "a.zip", device="cpu")
    env = gym.make("CartPoleFamily-v0", **member)
    if result.score == 500.0:  # every confirmation episode lasted 500 steps
        for seed in result.seeds[:3]:
            obs, _ = env.reset(seed=seed)
            steps, done = 0, False
            while not done:
                obs, _, term, trunc, _ = env.step(int(model.predict(obs, deterministic=True)[0]))
                steps, done = steps + 1, term or trunc
            assert steps == 500


def _not_a_top(tmp_path: Path) -> str:
    path = tmp_path / "junk.zip"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("hello.txt", "not a model")
    return str(path)


def _an_agent_zip(tmp_path: Path) -> str:
    from stable_baselines3 import DQN

    path = tmp_path / "dqn.zip"  # a real SB3 zip, but an agent, not a conditioned top
    DQN("MlpPolicy", "CartPole-v1", buffer_size=1, device="cpu").save(path)
    return str(path)


BAD = {
    "unknown top name": (["no-such-top", "--task", "CartPoleFamily-v0"], "no top 'no-such-top'"),
    "a zip that is not a top": ([None, "--task", "CartPoleFamily-v0"], "not an SB3 model zip"),
    "an SB3 zip that is not a top": (["<agent>", "--task", "CartPoleFamily-v0"], "is not a conditioned top"),
    "a task of another family": (
        ["cartpole-family", "--task", "AcrobotFamily-v0"],
        "generates for CartPoleFamily",
    ),
    "a plain env": (["cartpole-family", "--task", "CartPole-v1"], "not a task of top"),
    "kwargs out of range": (["cartpole-family", "--task", 'CartPoleFamily-v0:{"length": -0.5}'], "length"),
    "a sign that is not one": (
        ["cartpole-family", "--task", 'CartPoleFamily-v0:{"force_sign": 2}'],
        "+1 or -1",
    ),
    "an unknown kwarg": (["cartpole-family", "--task", 'CartPoleFamily-v0:{"mass": 1}'], "mass"),
    "budget 0": (["cartpole-family", "--task", "CartPoleFamily-v0", "--budget", "0"], "budget"),
    "malformed JSON": (["cartpole-family", "--task", 'CartPoleFamily-v0:{"length": }'], "malformed JSON"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_is_one_line_exit_2_and_nothing_written(case: str, tmp_path: Path, capsys) -> None:
    argv, needle = BAD[case]
    argv = [
        _not_a_top(tmp_path) if a is None else _an_agent_zip(tmp_path) if a == "<agent>" else a for a in argv
    ]
    out = tmp_path / "agent.zip"
    before = set(tmp_path.iterdir())
    assert cli.main(["generate", *argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("rein2 generate: error:") and needle in err, err
    assert set(tmp_path.iterdir()) == before


def test_bad_input_from_the_console_script(tmp_path: Path) -> None:
    argv = [sys.executable, "-m", "rein2_tiers.cli", "generate", "nope", "--task", "CartPoleFamily-v0"]
    done = subprocess.run([*argv, "-o", "a.zip"], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and not any(tmp_path.iterdir())


def test_export_top_writes_a_top_that_generate_reads(tmp_path: Path, capsys) -> None:
    assert cli.main(["export-top", str(BUNDLED / "cartpole-family"), "-o", str(tmp_path / "top")]) == 0
    assert "wrote top" in capsys.readouterr().out
    assert sorted(p.name for p in (tmp_path / "top").iterdir()) == ["top.json", "top.npz"]
    a = generate(tmp_path / "top", TASK, out=tmp_path / "a.zip", seed=3)
    b = generate("cartpole-family", TASK, out=tmp_path / "b.zip", seed=3)
    assert (a.how, a.inner_steps, a.score, a.seeds) == (b.how, b.inner_steps, b.score, b.seeds)


def test_the_bundled_acrobot_top_generates_for_its_family(tmp_path: Path) -> None:
    from stable_baselines3 import DQN
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor

    from rein2_tiers.inner.acrobot_family import acrobot_heldout_members

    member = acrobot_heldout_members()["acro-mirror"]
    result = generate(
        "acrobot-family", f"rein2_tiers:AcrobotFamily-v0:{json.dumps(member)}", out=tmp_path / "a.zip"
    )
    assert result.env_id == "AcrobotFamily-v0" and result.threshold == -100.0
    assert result.solved == (result.score >= -100.0) and result.inner_steps <= result.budget
    model = DQN.load(tmp_path / "a.zip", device="cpu")
    env = Monitor(gym.make("AcrobotFamily-v0", **member))  # evaluate_policy's own episode bookkeeping
    mean, _ = evaluate_policy(model, env, n_eval_episodes=3)
    assert np.isfinite(mean) and model.action_space.n == 3


def test_the_bundled_equivariant_top_solves_an_unseen_sign_pattern_zero_shot(tmp_path: Path) -> None:
    """acro-reversed-cos1-loose: a sign pattern no training member has; the probe's 10 steps only."""
    from rein2_tiers.inner.acrobot_family import acrobot_heldout_members

    top = read_top("acrobot-equivariant")
    assert top.cfg.context == "probe_equivariant" and top.record["seed"] == 702
    member = acrobot_heldout_members()["acro-reversed-cos1-loose"]
    result = generate("acrobot-equivariant", member, out=tmp_path / "a.zip", seed=3)
    assert (result.how, result.inner_steps, result.solved) == ("zero-shot", 10, True)
    assert result.score > -90.0


def test_evaluate_scores_a_generated_agent_on_the_member_it_was_made_for(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``rein2 evaluate --kwargs``: the member's physics, not the family's default member."""
    agent = tmp_path / "agent.zip"
    task = 'CartPoleFamily-v0:{"force_sign": -1}'
    assert cli.main(["generate", "cartpole-family", "--task", task, "-o", str(agent)]) == 0
    base = ["evaluate", str(agent), "--env", "CartPoleFamily-v0", "--episodes", "10"]
    capsys.readouterr()
    assert cli.main([*base, "--kwargs", '{"force_sign": -1}']) == 0
    assert 'CartPoleFamily-v0 {"force_sign": -1}: 500.00 ± 0.00 over 10 episodes' in capsys.readouterr().out
    assert cli.main(base) == 0  # the default member pushes the other way: the agent falls at once
    assert float(capsys.readouterr().out.split(": ")[-1].split(" ±")[0]) < 50
    for kwargs, problem in [
        ('{"bogus": 1}', "CartPoleFamily-v0 takes no kwargs ['bogus']"),
        ("[1]", "--kwargs: want a JSON object"),
        ("{", "--kwargs: not JSON"),
    ]:
        assert cli.main([*base, "--kwargs", kwargs]) == 2
        err = capsys.readouterr().err
        assert problem in err and len(err.strip().splitlines()) == 1
