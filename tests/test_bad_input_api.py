"""The bad-input table, Python API and the file system: wrong argument types, Python objects in a
config, a run directory deleted under a run, a file-size limit (EFBIG), a finished run resumed.

Each is a ``Rein2Error`` (or, from the CLI, one stderr line and exit code 2), never a traceback,
and leaves no run directory behind when the run had no checkpoint yet.
"""

from __future__ import annotations

import os
import resource
import shutil
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml
from bad_input import finished_run, tree
from conftest import ROOT, meta_rows, tiny_dict
from stable_baselines3.common.callbacks import BaseCallback

from rein2_tiers import cli
from rein2_tiers.config import parse_config
from rein2_tiers.errors import ConfigError, RunDirError
from rein2_tiers.run import FinishedRunResult, train


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return finished_run(tmp_path_factory)


def _small() -> dict[str, Any]:
    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=4)
    return data


@pytest.mark.parametrize(
    ("call", "expect"),
    [
        (lambda: train(None), "config: expected a RunConfig, a mapping or a YAML path, got NoneType"),  # type: ignore[arg-type]
        (lambda: train(5), "config: expected a RunConfig, a mapping or a YAML path, got int"),  # type: ignore[arg-type]
        (lambda: train(_small(), resume=5), "resume: expected a run directory path, got int"),  # type: ignore[arg-type]
        (lambda: train({"name": 3}), "name: Input should be a valid string"),
    ],
    ids=["train(None)", "train(5)", "resume=5", "train(bad dict)"],
)
def test_api_arguments_of_the_wrong_type_are_config_errors(
    call: Any, expect: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # a mistaken default out_dir would land here (restored afterwards)
    with pytest.raises(ConfigError) as err:
        call()
    assert expect in str(err.value)
    assert list(tmp_path.iterdir()) == []


def _schedule(progress: float) -> float:
    return 3e-4 * progress


def test_a_dict_and_a_callable_learning_rate_train_checkpoint_and_resume(tmp_path: Path) -> None:
    """train(dict) is validated like YAML; a schedule function counts by its name in the fingerprint."""
    data = _small()
    data["hierarchy"]["nodes"][0]["learner"]["kwargs"]["learning_rate"] = _schedule
    result = train(data, out_dir=tmp_path)
    assert result.meta_steps == 8 and (result.run_dir / "checkpoint" / "manifest.json").is_file()
    data["train"]["meta_steps"] = 16
    assert train(data, resume=result.run_dir).meta_steps == 16
    assert len(meta_rows(result.run_dir)) == 16


class _DeleteRunDir(BaseCallback):
    def __init__(self, run_dir: Path) -> None:
        super().__init__()
        self.run_dir = run_dir

    def _on_step(self) -> bool:
        if self.num_timesteps == 6:
            shutil.rmtree(self.run_dir)
        return True


def test_a_run_directory_deleted_mid_run_stops_the_run_and_is_not_recreated(tmp_path: Path) -> None:
    run_dir = tmp_path / "tiny"
    with pytest.raises(RunDirError, match="was deleted or replaced during the run; stopped"):
        train(_small(), out_dir=tmp_path, callbacks={"meta": _DeleteRunDir(run_dir)})
    assert not run_dir.exists() and list(tmp_path.iterdir()) == []


def test_a_file_size_limit_is_one_line_and_leaves_no_run(tmp_path: Path) -> None:
    """EFBIG (RLIMIT_FSIZE below the size of a model zip, SIGXFSZ ignored as under many supervisors)."""
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(_small()))

    def limit() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))

    proc = subprocess.run(
        [sys.executable, "-m", "rein2_tiers.cli", "train", str(config), "--out", str(tmp_path / "out")],
        env={**os.environ, "PYTHONPATH": str(ROOT), "PYTHONDONTWRITEBYTECODE": "1"},
        preexec_fn=limit,
        capture_output=True,
        text=True,
        timeout=300,
    )
    err = proc.stderr.strip()
    assert proc.returncode == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert "a file grew past the size limit: File too large" in err, err
    assert list((tmp_path / "out").iterdir()) == []


def test_batch_rollouts_may_change_on_resume(finished: Path, tmp_path: Path) -> None:
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    (run / "result.json").unlink()
    data = _small()
    data["evaluation"]["batch_rollouts"] = False
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(data))
    assert cli.main(["train", str(config), "--resume", str(run)]) == 0
    assert (run / "result.json").is_file()


def test_a_finished_run_is_returned_as_finished_and_untouched(
    finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The decision is taken under the run's lock, so a resume racing a finishing run says it had
    finished instead of printing the result as its own."""
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    before = tree(tmp_path)
    assert isinstance(train(parse_config(_small()), resume=run), FinishedRunResult)
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(_small()))
    before = tree(tmp_path)
    assert cli.main(["train", str(config), "--resume", str(run)]) == 0
    assert (
        f"run {run} is finished (8 meta-steps, result.json exists): nothing to resume"
        in capsys.readouterr().out
    )
    assert tree(tmp_path) == before
