"""Training end to end: logs, determinism, the exported prepared agent, checkpoints, resume."""

from __future__ import annotations

import itertools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import CONFIGS, ROOT, meta_rows, tiny_dict

from rein2_tiers import cli
from rein2_tiers.config import load_config, parse_config
from rein2_tiers.errors import CheckpointError, ConfigError
from rein2_tiers.run import train


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("runs")
    return train(parse_config(tiny_dict()), out_dir=out)


def test_every_meta_step_is_logged_with_both_axes(finished_run) -> None:
    rows = meta_rows(finished_run.run_dir)
    assert [int(r["meta_step"]) for r in rows] == list(range(1, 17))
    inner = [int(r["inner_steps"]) for r in rows]
    assert all(b > a for a, b in itertools.pairwise(inner)) and inner[-1] == finished_run.inner_steps
    best = [float(r["inner/best"]) for r in rows]
    assert best == sorted(best)
    assert {"inner/score", "meta/reward", "meta/inner_steps"} <= set(rows[0])
    assert (finished_run.run_dir / "sb3" / "meta" / "progress.csv").exists()


def test_same_config_and_seed_give_identical_logs(finished_run, tmp_path: Path) -> None:
    again = train(parse_config(tiny_dict()), out_dir=tmp_path)
    strip = lambda rows: [{k: v for k, v in r.items() if not k.startswith("time")} for r in rows]  # noqa: E731
    assert strip(meta_rows(again.run_dir)) == strip(meta_rows(finished_run.run_dir))
    other = parse_config({**tiny_dict(), "seed": 1})
    assert strip(meta_rows(train(other, out_dir=tmp_path).run_dir)) != strip(meta_rows(finished_run.run_dir))


@pytest.mark.slow
def test_prepared_agent_loads_without_rein2_and_reproduces_the_score(finished_run) -> None:
    """A fresh Python that never imports rein2_tiers loads the zip and scores it with SB3."""
    leaf = finished_run.leaves["inner"]
    result = json.loads((finished_run.run_dir / "result.json").read_text())
    assert result["leaves"]["inner"]["mean"] == pytest.approx(leaf.mean)
    script = f"""
import sys, numpy as np, gymnasium as gym
from stable_baselines3 import DQN
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import DummyVecEnv
model = DQN.load({leaf.path!r})
scores = []
for s in {leaf.seeds!r}:
    venv = DummyVecEnv([lambda: gym.make("CartPole-v1")])
    venv.seed(s)
    r, _ = evaluate_policy(model, venv, n_eval_episodes=1, deterministic=True, return_episode_rewards=True)
    scores.append(r[0])
assert "rein2_tiers" not in sys.modules
print(np.mean(scores))
"""
    assert result["leaves"]["inner"]["seeds"] == leaf.seeds
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, cwd="/")
    assert float(out.stdout.strip()) == pytest.approx(leaf.mean)


def test_cli_train_and_evaluate(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = cli.main(
        [
            "train",
            str(CONFIGS / "tiny_two_tier.yaml"),
            "--out",
            str(tmp_path),
            "--meta-steps",
            "8",
            "--seed",
            "3",
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert "prepared inner (CartPole-v1)" in out
    zip_path = tmp_path / "tiny_two_tier" / "prepared" / "inner.zip"
    assert cli.main(["evaluate", str(zip_path), "--env", "CartPole-v1", "--episodes", "5"]) == 0
    assert "±" in capsys.readouterr().out
    assert cli.main(["evaluate", str(tmp_path / "nope.zip"), "--env", "CartPole-v1"]) == 2
    meta = tmp_path / "tiny_two_tier" / "models" / "meta.zip"
    assert meta.exists()


def test_corrupt_checkpoint_is_refused_and_nothing_else_is_touched(finished_run, tmp_path: Path) -> None:
    import shutil

    run = tmp_path / "copy"
    shutil.copytree(finished_run.run_dir, run)
    (run / "result.json").unlink()  # an unfinished run: a finished one is never resumed
    (run / "checkpoint" / "arrays.npz").write_bytes(b"garbage")
    before = {p: p.read_bytes() for p in run.rglob("*") if p.is_file()}
    with pytest.raises(CheckpointError, match=r"corrupt: arrays\.npz"):
        train(parse_config(tiny_dict()), resume=run)
    assert {p: p.read_bytes() for p in run.rglob("*") if p.is_file()} == before


def test_mismatched_checkpoint_is_refused(finished_run, tmp_path: Path, capsys) -> None:
    import shutil

    run = tmp_path / "copy"
    shutil.copytree(finished_run.run_dir, run)
    (run / "result.json").unlink()
    other = tmp_path / "other.yaml"
    import yaml

    data = tiny_dict()
    data["seed"] = 5
    other.write_text(yaml.safe_dump(data))
    assert cli.main(["train", str(other), "--resume", str(run)]) == 2
    assert "different config" in capsys.readouterr().err


@pytest.mark.slow
def test_resume_after_sigkill(tmp_path: Path) -> None:
    """Kill a CLI run with SIGKILL once its first checkpoint exists; --resume finishes it."""
    import yaml

    data = tiny_dict()
    # Far more meta-steps than it will get: the kill, not a race with the end, stops it.
    data["train"].update(meta_steps=100_000, checkpoint_every=16, log_formats=["csv", "tensorboard"])
    data["evaluation"]["episodes"] = 2
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(data))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "rein2_tiers.cli", "train", str(config), "--out", str(tmp_path)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    run = tmp_path / "tiny"
    deadline = time.time() + 120
    # Synchronise on the file, not on a sleep: the first checkpoint is complete once it exists
    # (it is renamed into place whole), and the kill may then land anywhere, even mid-checkpoint.
    while time.time() < deadline and not (run / "checkpoint" / "state.json").exists():
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (run / "result.json").exists(), "the run finished before it could be killed"
    saved = json.loads((run / "checkpoint" / "state.json").read_text())["meta_steps"]
    assert saved % 16 == 0 and saved > 0
    data["train"]["meta_steps"] = saved + 32
    config.write_text(yaml.safe_dump(data))
    assert cli.main(["train", str(config), "--resume", str(run)]) == 0
    rows = meta_rows(run)
    assert [int(r["meta_step"]) for r in rows] == list(range(1, saved + 33))
    assert json.loads((run / "result.json").read_text())["meta_steps"] == saved + 32


@pytest.mark.slow
def test_console_script_smoke() -> None:
    out = subprocess.run(
        ["rein2", "validate", str(CONFIGS / "tiny_two_tier.yaml")], capture_output=True, text=True
    )
    assert out.returncode == 0 and "config OK" in out.stdout


@pytest.mark.slow
def test_cli_train_is_quiet_and_runs_exactly_the_meta_steps_asked(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """20 is no multiple of the tiny PPO's rollout (8): still exactly 20; no SB3 table without -v."""
    import yaml

    data = tiny_dict()
    data["train"]["log_formats"] = ["stdout", "csv"]
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(data))
    assert cli.main(["train", str(config), "--out", str(tmp_path), "--meta-steps", "20"]) == 0
    out = capsys.readouterr().out
    assert "total_timesteps" not in out and "Logging to" not in out and "20 meta-steps" in out
    rows = meta_rows(tmp_path / "tiny")
    assert [int(r["meta_step"]) for r in rows] == list(range(1, 21))
    assert json.loads((tmp_path / "tiny" / "result.json").read_text())["meta_steps"] == 20
    assert cli.main(["train", str(config), "--out", str(tmp_path), "--meta-steps", "8", "-v"]) == 0
    assert "total_timesteps" in capsys.readouterr().out  # -v brings SB3's tables back


def test_csv_columns_have_a_fixed_order(finished_run) -> None:
    with open(finished_run.run_dir / "meta_steps" / "progress.csv") as f:
        header = f.readline().strip().split(",")
    assert header[:2] == ["meta_step", "inner_steps"] and header[2:] == sorted(header[2:])


def test_per_node_callbacks_reach_learn_and_results_come_back(tmp_path: Path) -> None:
    from stable_baselines3.common.callbacks import BaseCallback

    class Count(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.steps = 0

        def _on_step(self) -> bool:
            self.steps += 1
            return True

    count = Count()
    result = train(parse_config(tiny_dict()), out_dir=tmp_path, callbacks={"meta": count})
    assert count.steps == result.meta_steps == 16 and count.model is result.models["meta"]
    meta, inner = result.nodes["meta"], result.nodes["inner"]
    assert meta.reward_start is not None and meta.reward_end is not None and meta.best is not None
    assert inner.best == result.nodes["inner"].best and inner.inner_steps == meta.inner_steps > 0
    with pytest.raises(ConfigError, match="not learning nodes"):
        train(parse_config(tiny_dict()), out_dir=tmp_path, callbacks={"inner": count})


@pytest.mark.parametrize("three_tier", [False, True], ids=["two-tier", "factory"])
def test_a_callback_that_returns_false_ends_the_run(tmp_path: Path, three_tier: bool) -> None:
    """SB3's way to stop early (e.g. StopTrainingOnRewardThreshold): the run ends and exports there."""
    from stable_baselines3.common.callbacks import BaseCallback

    class StopAfter(BaseCallback):
        def _on_step(self) -> bool:
            return self.n_calls < 3

    cfg = load_config(CONFIGS / "tiny_three_tier.yaml") if three_tier else parse_config(tiny_dict())
    node = cfg.hierarchy.nodes[0].id
    result = train(cfg, out_dir=tmp_path, callbacks={node: StopAfter()})
    assert 3 <= result.meta_steps < cfg.train.meta_steps
    assert len(meta_rows(result.run_dir)) == result.meta_steps
    assert all(Path(leaf.path).is_file() for leaf in result.leaves.values())


def test_a_single_agent_trains_directly_on_its_outer_env(finished_run) -> None:
    """No factory view in between: the meta-learner's SB3 env wraps the OuterEnv itself."""
    from rein2_tiers.envs.outer import OuterEnv

    venv = finished_run.models["meta"].get_env()
    assert venv.num_envs == 1 and isinstance(venv.envs[0].unwrapped, OuterEnv)
