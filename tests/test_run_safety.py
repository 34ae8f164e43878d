"""Run directories and files from elsewhere: locks, finished runs, atomic creation, safe agent loading."""

from __future__ import annotations

import base64
import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import threading
import zipfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest
import torch
from conftest import ROOT, session_tmp, tiny_dict
from stable_baselines3 import A2C, DQN, PPO
from test_bad_input import CASES, TRAIN

from rein2_tiers import (
    CheckpointError,
    ConfigError,
    Rein2Error,
    cli,
    evaluate_prepared,
    load_config,
    make_backend,
    parse_config,
    train,
)
from rein2_tiers.rundir import RunLock, create_run_dir, describe_status, lock_owner


class _Marker:
    """Unpickling this creates a file: the proof that a loader executed pickled code."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __reduce__(self) -> tuple[Any, ...]:
        return (open, (str(self.path), "w"))


@pytest.fixture(scope="module")
def dqn_zip(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("agents") / "dqn.zip"
    DQN("MlpPolicy", gym.make("CartPole-v1"), policy_kwargs={"net_arch": [16]}, buffer_size=1, seed=0).save(
        path
    )
    return path


def _poisoned(src: Path, dst: Path, marker: Path, member: str) -> None:
    """A copy of ``src`` whose ``member`` (``data`` or ``policy.pth``) carries the marker pickle."""
    with zipfile.ZipFile(src) as z:
        files = {name: z.read(name) for name in z.namelist()}
    payload = pickle.dumps(_Marker(marker))
    if member == "data":
        data = json.loads(files["data"])
        for key in ("policy_class", "observation_space", "action_space", "lr_schedule"):
            data[key][":serialized:"] = base64.b64encode(payload).decode()
        files["data"] = json.dumps(data).encode()
    else:
        files[member] = payload
    with zipfile.ZipFile(dst, "w") as z:
        for name, content in files.items():
            z.writestr(name, content)


def test_a_malicious_pickle_in_data_is_never_executed(dqn_zip: Path, tmp_path: Path) -> None:
    marker, agent = tmp_path / "pwned", tmp_path / "agent.zip"
    _poisoned(dqn_zip, agent, marker, "data")
    mean, std = evaluate_prepared(agent, "CartPole-v1", episodes=5)
    assert not marker.exists()  # loaded from JSON + weights, nothing unpickled
    # and it is the same agent: SB3's own load of the clean zip scores the same episodes the same
    assert (mean, std) == evaluate_prepared(dqn_zip, "CartPole-v1", episodes=5, trust=True)
    with pytest.raises(Rein2Error):  # --trust really unpickles (SB3's load): the payload is live
        evaluate_prepared(agent, "CartPole-v1", episodes=2, trust=True)
    assert marker.exists()


def test_a_malicious_pickle_in_the_weights_is_refused(dqn_zip: Path, tmp_path: Path, capsys) -> None:
    marker, agent = tmp_path / "pwned", tmp_path / "agent.zip"
    _poisoned(dqn_zip, agent, marker, "policy.pth")
    assert cli.main(["evaluate", str(agent), "--env", "CartPole-v1", "--episodes", "2"]) == 2
    err = capsys.readouterr().err.strip()
    assert "the weights in" in err and "do not load" in err and len(err.splitlines()) == 1
    assert not marker.exists()


def test_the_safe_loader_gives_the_same_agent_as_sb3_load(dqn_zip: Path) -> None:
    from rein2_tiers.prepared import load_agent

    env = gym.make("CartPole-v1")
    ours, theirs = load_agent(dqn_zip, env, "CartPole-v1"), DQN.load(dqn_zip, device="cpu")
    for a, b in zip(ours.policy.state_dict().values(), theirs.policy.state_dict().values(), strict=True):
        assert torch.equal(a, b)


@pytest.mark.parametrize("algo", [PPO, A2C], ids=["ppo", "a2c"])
def test_evaluate_detects_the_algorithm_from_the_zip(algo: Any, tmp_path: Path, capsys) -> None:
    path = tmp_path / "agent.zip"
    algo("MlpPolicy", gym.make("CartPole-v1"), n_steps=8, seed=0).save(path)
    assert cli.main(["evaluate", str(path), "--env", "CartPole-v1", "--episodes", "2"]) == 0
    assert "over 2 episodes" in capsys.readouterr().out
    other = "a2c" if algo is PPO else "ppo"
    assert cli.main(["evaluate", str(path), "--env", "CartPole-v1", "--algo", other]) == 2
    assert f"holds a {algo.__name__} agent" in capsys.readouterr().err


def test_a_lock_held_by_a_live_process_refuses_then_goes_stale_when_it_dies(tmp_path: Path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    script = "import sys; from pathlib import Path; from rein2_tiers.rundir import RunLock; "
    script += f"RunLock(Path({str(run)!r})).acquire(); print('locked', flush=True); sys.stdin.read()"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-c", script], stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, text=True
    )
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "locked"
        assert lock_owner(run) == proc.pid
        with pytest.raises(Rein2Error, match=f"in use by pid {proc.pid}"):
            RunLock(run).acquire()
        assert "being trained now by pid" in describe_status(run)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert (run / ".lock").read_text().strip() == str(proc.pid)  # the file stays, the lock is gone
    assert lock_owner(run) is None
    with RunLock(run):
        assert (run / ".lock").read_text().strip() == str(os.getpid())
    assert not (run / ".lock").exists()


def test_simultaneous_runs_with_the_same_out_get_distinct_directories(tmp_path: Path) -> None:
    made: list[Path] = []
    errors: list[BaseException] = []
    start = threading.Barrier(50)

    def make() -> None:
        start.wait()
        try:
            made.append(create_run_dir(tmp_path / "runs", "same"))
        except BaseException as err:
            errors.append(err)

    threads = [threading.Thread(target=make) for _ in range(50)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(set(made)) == 50


def test_a_finished_run_has_result_json_and_says_so(tmp_path: Path, capsys) -> None:
    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=8)
    run = train(parse_config(data), out_dir=tmp_path).run_dir
    assert (run / "result.json").is_file() and not list(run.glob(".*tmp")) and not (run / ".lock").exists()
    assert cli.main(["status", str(run)]) == 0
    assert "finished, 8 meta-steps" in capsys.readouterr().out
    (run / "result.json").unlink()
    assert cli.main(["status", str(run)]) == 0
    out = capsys.readouterr().out
    assert "unfinished (no result.json); last checkpoint at meta-step 8; continue it with:" in out
    assert f"rein2 train --resume {run}" in out  # its config.json is the run
    assert (
        cli.main(["evaluate", str(run / "prepared" / "inner.zip"), "--env", "CartPole-v1", "--episodes", "1"])
        == 0
    )
    assert "comes from the unfinished run" in capsys.readouterr().err


def test_the_api_raises_rein2_errors_with_the_cli_text(tmp_path: Path) -> None:
    bad = tiny_dict()
    bad["hierarchy"]["nodes"][0]["learner"]["kwargs"]["learning_rate"] = -1.0
    with pytest.raises(ConfigError, match=r"nodes\[0\].learner.kwargs.learning_rate: must be > 0"):
        train(parse_config(bad), out_dir=tmp_path / "out")
    assert not (tmp_path / "out").exists()  # checked before anything is written
    with pytest.raises(ConfigError, match="episodes: must be at least 1"):
        evaluate_prepared(tmp_path / "x.zip", "CartPole-v1", episodes=0)
    with pytest.raises(Rein2Error, match="unknown backend 'gpu'; known: ray, serial, vector"):
        make_backend("gpu")
    with pytest.raises(KeyError):  # still a KeyError for callers that expect one
        make_backend("gpu")
    (tmp_path / "c.yaml").write_text("seed: 1\nseed: 2\n")
    with pytest.raises(ConfigError, match="line 2: duplicate key 'seed'"):
        load_config(tmp_path / "c.yaml")


@pytest.mark.parametrize("name", [n for n, c in CASES.items() if c.argv == TRAIN and c.prepare is not None])
def test_validate_catches_what_train_refuses(name: str, tmp_path: Path, capsys) -> None:
    """Every config that ``train`` refuses at start, ``validate`` refuses with the same line."""
    cfg_dir = tmp_path / "cfg"
    cfg_dir.mkdir()
    (cfg_dir / "c.yaml").write_text(json.dumps(tiny_dict()))
    prepare = CASES[name].prepare
    assert prepare is not None
    prepare(cfg_dir, tmp_path)
    assert cli.main(["validate", str(cfg_dir / "c.yaml")]) == 2
    err = capsys.readouterr().err
    assert CASES[name].expect in err
    assert cli.main(["train", str(cfg_dir / "c.yaml"), "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.replace("rein2 train", "rein2 validate") == err


def test_an_unexpected_error_shows_its_traceback_and_asks_for_a_report(monkeypatch, capsys) -> None:
    def broken(args: Any) -> int:
        raise RuntimeError("boom")

    monkeypatch.setattr(cli, "_validate", broken)
    assert cli.main(["validate", "x.yaml"]) == cli.EXIT_BUG
    err = capsys.readouterr().err
    assert "Traceback" in err and "RuntimeError: boom" in err and "please report it" in err


@pytest.mark.parametrize(
    "backend", ["vector", pytest.param("ray", marks=pytest.mark.ray)], ids=["vector", "ray"]
)
def test_the_cli_leaves_nothing_in_the_temp_folder(backend: str, tmp_path: Path) -> None:
    """A whole ``rein2 train`` + ``evaluate`` in a subprocess whose TMPDIR starts empty."""
    tmp = Path(session_tmp()) / f"c{backend[0]}"  # short: Ray's socket paths must stay < 108 chars
    tmp.mkdir()
    config = tmp_path / "c.yaml"
    data = tiny_dict()
    data["train"].update(meta_steps=8, log_formats=["stdout", "csv", "tensorboard"])
    config.write_text(json.dumps(data))
    env = {**os.environ, "PYTHONPATH": str(ROOT), "TMPDIR": str(tmp)}
    env.pop("SB3_LOGDIR", None)
    run = [sys.executable, "-m", "rein2_tiers.cli"]
    train_cmd = [*run, "train", str(config), "--out", str(tmp_path / "out"), "--backend", backend]
    subprocess.run(train_cmd, env=env, check=True, capture_output=True)
    agent = tmp_path / "out" / "tiny" / "prepared" / "inner.zip"
    subprocess.run(
        [*run, "evaluate", str(agent), "--env", "CartPole-v1", "--episodes", "2"], env=env, check=True
    )
    # torch creates its (reused, per-user) inductor cache folder when an optimizer is built.
    assert {p.name for p in tmp.iterdir()} <= {
        f"torchinductor_{os.environ.get('USER', 'root')}",
        "torchinductor_root",
    }


def test_checkpoints_load_weights_only(tmp_path: Path) -> None:
    """A checkpoint model zip with a malicious ``data`` pickle resumes without running it;
    a pickled object array in ``arrays.npz`` is refused."""
    import hashlib

    import numpy as np

    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=8)
    run = train(parse_config(data), out_dir=tmp_path).run_dir
    (run / "result.json").unlink()
    ckpt, marker = run / "checkpoint", tmp_path / "pwned"

    def rehash() -> None:
        files = json.loads((ckpt / "manifest.json").read_text())
        (ckpt / "manifest.json").write_text(
            json.dumps({rel: hashlib.sha256((ckpt / rel).read_bytes()).hexdigest() for rel in files})
        )

    model = ckpt / "models" / "meta.zip"
    _poisoned(model, tmp_path / "meta.zip", marker, "data")
    shutil.copyfile(tmp_path / "meta.zip", model)
    rehash()
    assert train(parse_config(data), resume=run).meta_steps == 8
    assert not marker.exists()

    (run / "result.json").unlink()
    with np.load(ckpt / "arrays.npz") as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["evil"] = np.array([_Marker(marker)], dtype=object)
    np.savez(ckpt / "arrays.npz", allow_pickle=True, **arrays)
    rehash()
    with pytest.raises(CheckpointError, match="cannot be read"):
        train(parse_config(data), resume=run)
    assert not marker.exists()


def test_resume_of_a_finished_run_changes_nothing_and_more_steps_extend_it(tmp_path: Path, capsys) -> None:
    import hashlib

    import yaml

    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=8)
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(data))
    run = train(parse_config(data), out_dir=tmp_path / "out").run_dir

    def hashes() -> dict[str, str]:
        return {
            str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(run.rglob("*")) if p.is_file()
        }

    before = hashes()
    assert cli.main(["train", str(config), "--resume", str(run)]) == 0
    assert "is finished (8 meta-steps, result.json exists): nothing to resume" in capsys.readouterr().out
    assert hashes() == before
    assert cli.main(["train", str(config), "--resume", str(run), "--meta-steps", "16"]) == 0
    assert json.loads((run / "result.json").read_text())["meta_steps"] == 16
