"""A run can be stopped at any moment of its life and continued to the uninterrupted result.

``rein2 train`` runs in a real process on a tiny config (forked after the heavy imports); the test
hook ``REIN2_SIGNAL_AT`` (``rundir.file_event``: unset, it does nothing) makes it signal itself at
one file event — the run directory created, ``config.json`` written, the first checkpoint being
written, the export — with SIGTERM, SIGINT or SIGKILL. A SIGTERM / SIGINT gives one stderr line with the
command to continue (``--resume``) or, when nothing was written, to run again, and exit code
128 + n; the command it names (or ``--resume`` after a SIGKILL) then gives the same log rows and
result as a run that was never stopped. All kills run at once, in parallel.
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
from conftest import ROOT, assert_same_files, tiny_dict

from rein2_tiers import cli
from rein2_tiers.config import parse_config
from rein2_tiers.run import train
from rein2_tiers.rundir import EVENTS, SIGNAL_AT

KILLS = [
    ("run_dir_created", "SIGTERM"),
    ("run_dir_created", "SIGKILL"),
    ("config_written", "SIGINT"),  # once a tqdm_rich AttributeError traceback
    ("config_written", "SIGTERM"),
    ("config_written", "SIGKILL"),
    ("checkpoint_writing", "SIGTERM"),
    ("checkpoint_writing", "SIGKILL"),
    ("export", "SIGTERM"),
    ("export", "SIGINT"),
    ("export", "SIGKILL"),
]


def _config() -> dict[str, Any]:
    data = tiny_dict()
    data["train"].update(meta_steps=16, checkpoint_every=8, progress_bar=True)
    return data


@pytest.fixture(scope="module")
def killed(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str], tuple[Path, Path, Any]]:
    """Every kill, started at once: (event, signal) -> (config, out folder, (exit code, stderr)).

    One interpreter imports torch and SB3 once and forks the ten ``rein2 train`` processes
    (``tests/forked_cli.py``): each is a real process that runs the CLI as ``python -m`` does and
    gets its real signal; the ten fresh interpreters it replaces spent ~50 s of CPU on imports alone.
    """
    root = tmp_path_factory.mktemp("signals")
    jobs = []
    for event, sig in KILLS:
        folder = root / f"{event}-{sig}"
        folder.mkdir()
        (folder / "c.yaml").write_text(yaml.safe_dump(_config()))
        argv = ["train", str(folder / "c.yaml"), "--out", str(folder / "out")]
        streams = {"stdout": str(folder / "stdout"), "stderr": str(folder / "stderr")}
        jobs.append({"argv": argv, "env": {SIGNAL_AT: f"{event}:{sig}"}, **streams})
    (root / "jobs.json").write_text(json.dumps(jobs))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    forked = [sys.executable, str(ROOT / "tests" / "forked_cli.py"), str(root / "jobs.json")]
    done = subprocess.run(forked, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    codes = json.loads(done.stdout.strip().splitlines()[-1])
    out = {}
    for (event, sig), code in zip(KILLS, codes, strict=True):
        folder = root / f"{event}-{sig}"
        out[event, sig] = (folder / "c.yaml", folder / "out", (code, (folder / "stderr").read_text()))
    return out


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("whole")
    (folder / "c.yaml").write_text(yaml.safe_dump(_config()))  # the killed runs' YAML: their key order
    return train(folder / "c.yaml", out_dir=folder).run_dir


def test_every_event_is_a_real_moment_of_a_run() -> None:
    assert {event for event, _ in KILLS} == set(EVENTS)


@pytest.mark.parametrize(("event", "sig"), KILLS, ids=[f"{e}-{s}" for e, s in KILLS])
def test_a_signal_at_any_file_event_continues_to_the_uninterrupted_result(
    event: str, sig: str, killed: dict[tuple[str, str], tuple[Path, Path, Any]], uninterrupted: Path
) -> None:
    config, out, (code, err) = killed[event, sig]
    run = out / "tiny"
    number = signal.Signals[sig].value
    if sig == "SIGKILL":
        assert code == -number, err
        command = ["train", str(config), "--resume", str(run)]
    else:
        lines = err.strip().splitlines()
        assert code == 128 + number, err
        assert len(lines) == 1 and "Traceback" not in err, err
        assert lines[0].startswith(f"rein2 train: stopped by {sig}"), err
        how = "run it again with: " if event == "run_dir_created" else "with: "
        assert how in lines[0], err
        command = lines[0].split(" with: rein2 ", 1)[1].split()
    if event == "run_dir_created" and sig != "SIGKILL":
        assert not run.exists()  # nothing was written: the same command starts it again
    else:
        assert not (run / "result.json").exists()
    assert cli.main(command) == 0
    assert_same_files(run, uninterrupted)


def test_a_stop_signal_cuts_a_long_evaluation_within_seconds(tmp_path: Path) -> None:
    """An evaluation far longer than a meta-step should be (serial backend, 2000 MountainCar episodes of
    200 steps: tens of seconds) does not hold a SIGTERM back past ``evaluation.stop.GRACE``."""
    from rein2_tiers.evaluation.stop import GRACE

    data = tiny_dict(env="MountainCar-v0", backend="serial")
    data["evaluation"]["episodes"] = 2000
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(data))
    proc = subprocess.Popen(
        [sys.executable, "-m", "rein2_tiers.cli", "train", str(config), "--out", str(tmp_path / "out")],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    run = tmp_path / "out" / "tiny"
    deadline = time.monotonic() + 300
    while not (run / "config.json").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # inside the first meta-step's evaluation
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    waited = time.monotonic() - sent
    assert proc.returncode == 143, err
    assert len(err.strip().splitlines()) == 1, err
    assert "stopped by SIGTERM during a meta-step (an evaluation was cut short)" in err
    assert "before the first checkpoint; nothing to keep yet; start it afresh with:" in err
    assert waited < GRACE + 10, waited  # the grace, plus a loaded machine's slack


def _wait_rows(log: Path, rows: int, proc: subprocess.Popen[str]) -> None:
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if log.is_file() and len(log.read_text().splitlines()) > rows:
            return
        time.sleep(0.05)


def test_a_stop_signal_cuts_a_long_update_within_seconds(tmp_path: Path) -> None:
    """A PPO update of 1000 epochs of 4 minibatches (tens of seconds on a busy machine) does not hold a
    SIGTERM back past ``evaluation.stop.GRACE``: an optimizer step pre-hook cuts it."""
    from rein2_tiers.evaluation.stop import GRACE

    data = tiny_dict()
    data["hierarchy"]["nodes"][0]["learner"]["kwargs"] = {"n_steps": 8, "batch_size": 2, "n_epochs": 1000}
    data["train"].update(meta_steps=24, checkpoint_every=8)
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(data))
    proc = subprocess.Popen(
        [sys.executable, "-m", "rein2_tiers.cli", "train", str(config), "--out", str(tmp_path / "out")],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_rows(tmp_path / "out" / "tiny" / "meta_steps" / "progress.csv", 8, proc)  # the rollout is done
    time.sleep(0.5)  # inside the first update
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    waited = time.monotonic() - sent
    assert proc.returncode == 143, err
    assert len(err.strip().splitlines()) == 1, err
    assert "stopped by SIGTERM during an update of a meta-learner (cut between two optimizer steps)" in err
    assert waited < GRACE + 10, waited  # the grace, plus a loaded machine's slack


def test_a_run_leaves_tmpdir_as_it_was(tmp_path: Path) -> None:
    """torch's optimizers import ``torch._dynamo``, whose import made ``$TMPDIR/torchinductor_<user>``."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(tiny_dict()))
    done = subprocess.run(
        [sys.executable, "-m", "rein2_tiers.cli", "train", str(config), "--out", str(tmp_path / "out")],
        env={**os.environ, "PYTHONPATH": str(ROOT), "TMPDIR": str(tmp)},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert list(tmp.iterdir()) == []


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie that nobody reaped has let go of every file)."""
    try:
        return Path(f"/proc/{pid}/status").read_text().split("State:")[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


def test_a_stopped_study_lets_go_of_its_trial_within_seconds(tmp_path: Path) -> None:
    """SIGTERM to ``rein2 study run``: its orphaned worker stops the trial, closes its CSVs and exits
    (it kept them open for 30 s while a rerun could already resume the trial)."""
    from rein2_tiers.evaluation.stop import GRACE

    data = tiny_dict()
    data["train"].update(meta_steps=100_000, checkpoint_every=8)
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(data))
    study = tmp_path / "s.yaml"
    study.write_text(f"name: s\ntrials:\n  - config: {tmp_path / 'c.yaml'}\n    seeds: [0]\n")
    argv = ["study", "run", str(study), "--workers", "1", "--results", str(tmp_path / "results")]
    proc = subprocess.Popen(
        [sys.executable, "-m", "rein2_tiers.cli", *argv],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline, logs = time.monotonic() + 300, []
    while not logs and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
        # a glob of the one path, not rglob: the run renames its checkpoint folders while this looks
        logs = list((tmp_path / "results").glob("s/runs/*/meta_steps/progress.csv"))
    run = logs[0].parents[1]
    time.sleep(1.0)
    worker = int((run / ".lock").read_text())
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    while _alive(worker) and time.monotonic() - sent < 60:
        time.sleep(0.1)
    waited = time.monotonic() - sent
    assert not _alive(worker), "the worker trains on as an orphan"
    assert waited < GRACE + 15, waited
    assert not (run / ".lock").exists() and (run / "checkpoint").is_dir()


def test_a_stopped_run_closes_its_logs_before_it_lets_go_of_its_lock(tmp_path: Path) -> None:
    """Nothing of a stopped run stays open: a rerun that takes the lock owns every file."""
    from stable_baselines3.common.callbacks import BaseCallback

    from rein2_tiers.errors import TrainingInterrupted

    class SignalAt(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps == 10:
                os.kill(os.getpid(), signal.SIGTERM)
            return True

    data = tiny_dict()
    data["train"].update(meta_steps=32, checkpoint_every=8)
    with pytest.raises(TrainingInterrupted):
        train(parse_config(data), out_dir=tmp_path, callbacks={"meta": [SignalAt()]})
    open_files = [os.readlink(f) for f in Path("/proc/self/fd").iterdir() if f.is_symlink()]
    assert not [f for f in open_files if f.startswith(str(tmp_path))], open_files
    assert not (tmp_path / "tiny" / ".lock").exists()


@pytest.mark.slow
def test_a_run_cut_inside_an_update_resumes_to_the_uninterrupted_result(tmp_path: Path) -> None:
    """SIGTERM inside the second update (700 epochs of 16 minibatches): the checkpoint from before it
    is intact, and ``--resume`` gives the rows and result of a run that was never stopped."""
    data = tiny_dict()
    data["hierarchy"]["nodes"][0]["learner"]["kwargs"] = {"n_steps": 32, "batch_size": 2, "n_epochs": 700}
    data["train"].update(meta_steps=64, checkpoint_every=32)
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(data))
    proc = subprocess.Popen(
        [sys.executable, "-m", "rein2_tiers.cli", "train", str(config), "--out", str(tmp_path / "cut")],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    run = tmp_path / "cut" / "tiny"
    _wait_rows(run / "meta_steps" / "progress.csv", 64, proc)  # checkpoint at 32, second rollout done
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 143, err
    assert "during an update of a meta-learner" in err and "last checkpoint at meta-step 32" in err, err
    assert cli.main(["train", "--resume", str(run)]) == 0
    assert cli.main(["train", str(config), "--out", str(tmp_path / "whole")]) == 0
    assert_same_files(run, tmp_path / "whole" / "tiny")
