"""A stopped run resumes bit-identically: SIGKILL at any moment, SIGTERM / SIGINT with a checkpoint.

Each case runs a tiny config uninterrupted, then again in a subprocess that is stopped after a
checkpoint (synchronised on the checkpoint file, never on a sleep), resumes it, and compares
every CSV, ``config.json`` and ``result.json`` byte for byte (``result.json``'s ``wall_time`` aside:
``conftest.run_files``).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import CONFIGS, ROOT, assert_same_files, meta_rows, tiny_dict

from rein2_tiers import cli
from rein2_tiers.config import parse_config
from rein2_tiers.errors import CheckpointError
from rein2_tiers.run import train

# Run inside the subprocess: train, and SIGKILL itself a few env steps after the checkpoint of
# meta-step >= AFTER exists, so the kill lands mid-rollout and those steps are lost.
KILLER = """
import json, os, signal, sys
from pathlib import Path
from stable_baselines3.common.callbacks import BaseCallback
from rein2_tiers.config import parse_config
from rein2_tiers.run import train

data, out, after, agents = json.loads(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
state = out / data["name"] / "checkpoint" / "state.json"

class Kill(BaseCallback):
    seen = 0
    def _on_step(self):
        if state.exists() and json.loads(state.read_text())["meta_steps"] >= after:
            Kill.seen += 1
            if Kill.seen == 3:
                os.kill(os.getpid(), signal.SIGKILL)
        return True

train(parse_config(data), out_dir=out, callbacks={a: Kill() for a in agents})
"""


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def _ppo() -> dict[str, Any]:
    data = tiny_dict()
    data["train"]["meta_steps"] = 32
    return data


def _a2c() -> dict[str, Any]:
    data = tiny_dict(meta_algo="a2c")
    data["train"]["meta_steps"] = 32
    return data


def _n_envs() -> dict[str, Any]:
    data = tiny_dict()
    data["train"].update(n_envs=2, meta_steps=48, checkpoint_every=16)
    return data


def _factory() -> dict[str, Any]:
    data = yaml.safe_load((CONFIGS / "tiny_three_tier.yaml").read_text())
    data["train"].update(meta_steps=24, checkpoint_every=4)
    return data


def _conditioned() -> dict[str, Any]:
    from test_conditioned_train import tiny_conditioned

    return tiny_conditioned()  # a conditioned top: 3 tasks, probes, checkpoints every 12 meta-steps


CASES = {  # name: (config, kill after the checkpoint of this meta-step, learning nodes)
    "ppo": (_ppo, 8, ["meta"]),
    "a2c": (_a2c, 8, ["meta"]),
    "ppo_n_envs_2": (_n_envs, 16, ["meta"]),
    "factory_three_tier": (_factory, 8, ["top", "mid_ppo", "mid_a2c"]),
    "conditioned_top": (_conditioned, 12, ["meta"]),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_resume_after_sigkill_is_bit_identical(name: str, tmp_path: Path) -> None:
    make, after, agents = CASES[name]
    data = make()
    uninterrupted = train(parse_config(data), out_dir=tmp_path / "a").run_dir
    out = tmp_path / "b"
    proc = subprocess.run(
        [sys.executable, "-c", KILLER, json.dumps(data), str(out), str(after), *agents],
        env=_env(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    run = out / data["name"]
    saved = json.loads((run / "checkpoint" / "state.json").read_text())["meta_steps"]
    assert after <= saved < data["train"]["meta_steps"] and not (run / "result.json").exists()
    assert int(meta_rows(run)[-1]["meta_step"]) > saved  # killed after steps the checkpoint lacks
    train(parse_config(data), resume=run)
    assert_same_files(run, uninterrupted)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_stop_signal_writes_a_checkpoint_and_says_how_to_resume(sig: int, tmp_path: Path) -> None:
    """SIGTERM / SIGINT once the first checkpoint exists: a checkpoint at the next rollout start,
    the exact ``--resume`` command, exit code 128 + signal; resuming equals an uninterrupted run."""
    data = tiny_dict()
    # Far more meta-steps than it will get: the signal, not a race with the end, stops it.
    data["train"].update(meta_steps=100_000, checkpoint_every=16)
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(data))
    proc = subprocess.Popen(
        [sys.executable, "-m", "rein2_tiers.cli", "train", str(config), "--out", str(tmp_path)],
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    run = tmp_path / "tiny"
    deadline = time.time() + 120
    while time.time() < deadline and not (run / "checkpoint" / "state.json").exists():
        time.sleep(0.02)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err
    saved = json.loads((run / "checkpoint" / "state.json").read_text())["meta_steps"]
    name = signal.Signals(sig).name
    assert f"rein2 train: stopped by {name} at meta-step {saved}; checkpoint saved in {run}/checkpoint" in err
    assert f"continue it with: rein2 train --resume {run}" in err
    # Nothing since the last checkpoint is lost: it is where the run stopped, a rollout start.
    assert saved >= 16 and saved % 8 == 0 and len(meta_rows(run)) == saved
    assert not (run / "result.json").exists()
    total = saved + 16
    assert cli.main(["train", str(config), "--resume", str(run), "--meta-steps", str(total)]) == 0
    assert_same_files(run, train(config, meta_steps=total, out_dir=tmp_path / "a").run_dir)


def test_state_json_is_validated_field_by_field(tmp_path: Path) -> None:
    """A state.json that passes its manifest but has a wrong field is refused, naming the field."""
    import hashlib

    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=8)
    run = train(parse_config(data), out_dir=tmp_path).run_dir
    (run / "result.json").unlink()
    folder = run / "checkpoint"
    state = json.loads((folder / "state.json").read_text())
    state["agents"]["meta"]["num_timesteps"] = -1
    (folder / "state.json").write_text(json.dumps(state))
    manifest = json.loads((folder / "manifest.json").read_text())
    manifest["state.json"] = hashlib.sha256((folder / "state.json").read_bytes()).hexdigest()
    (folder / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(CheckpointError, match=r"invalid state\.json: agents\.meta\.num_timesteps"):
        train(parse_config(data), resume=run)


def _as_an_earlier_version_wrote_it(run_dir: Path, edit: Any = None) -> None:
    """Drop today's keys that sit at their defaults from config.json, as an earlier rein2_tiers
    (without them) wrote it, and give the checkpoint that version's fingerprint."""
    import hashlib

    from rein2_tiers.resume import _fingerprint

    saved = json.loads((run_dir / "config.json").read_text())
    for node in saved["hierarchy"]["nodes"]:
        for key in ("act_every", "hold_score", "shared_action"):
            node["outer"].pop(key)
    saved["evaluation"].pop("batch_rollouts")
    if edit is not None:
        edit(saved)
    (run_dir / "config.json").write_text(json.dumps(saved))
    ckpt = run_dir / "checkpoint"
    state = json.loads((ckpt / "state.json").read_text())
    state["fingerprint"] = _fingerprint(saved)
    (ckpt / "state.json").write_text(json.dumps(state))
    manifest = json.loads((ckpt / "manifest.json").read_text())
    manifest["state.json"] = hashlib.sha256((ckpt / "state.json").read_bytes()).hexdigest()
    (ckpt / "manifest.json").write_text(json.dumps(manifest))


def test_a_checkpoint_from_before_a_new_config_key_still_resumes(tmp_path: Path) -> None:
    """A key added to the schema later (at its default) must not turn old checkpoints stale."""
    data = tiny_dict()
    data["train"].update(meta_steps=16, checkpoint_every=8)
    whole = train(parse_config(data), out_dir=tmp_path / "whole").run_dir
    data["train"]["meta_steps"] = 8
    first = train(parse_config(data), out_dir=tmp_path / "parts")
    _as_an_earlier_version_wrote_it(first.run_dir)
    data["train"]["meta_steps"] = 16
    extended = train(parse_config(data), resume=first.run_dir)
    assert_same_files(extended.run_dir, whole, skip=["config.json"])  # written as the earlier version did


def test_an_earlier_checkpoint_of_another_config_is_still_refused(tmp_path: Path) -> None:
    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=8)
    first = train(parse_config(data), out_dir=tmp_path)
    _as_an_earlier_version_wrote_it(first.run_dir, edit=lambda saved: saved.update(seed=7))
    data["train"]["meta_steps"] = 16
    with pytest.raises(CheckpointError, match="different config"):
        train(parse_config(data), resume=first.run_dir)
