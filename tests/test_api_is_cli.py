"""The Python API is the CLI: ``train(config, seed=1)`` and ``rein2 train CONFIG --seed 1`` write the
same run, byte for byte, and are as quiet as each other; the torch thread count is the config's."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch
import yaml
from conftest import ROOT, assert_same_files, tiny_dict
from stable_baselines3.common.callbacks import BaseCallback

import rein2_tiers


class ThreadProbe(BaseCallback):
    """Reads torch's thread count at every step of the run (reading changes nothing)."""

    def __init__(self) -> None:
        super().__init__()
        self.seen: set[int] = set()

    def _on_step(self) -> bool:
        self.seen.add(torch.get_num_threads())
        return True


def _rein2() -> list[str]:
    script = Path(sys.executable).with_name("rein2")  # the console script beside this interpreter
    return [str(script)] if script.is_file() else [sys.executable, "-m", "rein2_tiers.cli"]


@pytest.mark.slow
def test_train_and_rein2_train_write_the_same_bytes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]
) -> None:
    data = tiny_dict()
    data["train"]["log_formats"] = ["stdout", "csv", "tensorboard"]  # stdout: only with verbose / -v
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(data))
    monkeypatch.chdir(tmp_path)  # both write x/tiny: the same prepared-agent paths in result.json

    before = torch.get_num_threads()
    torch.set_num_threads(2)  # the caller's setting: the run uses the config's, then gives it back
    probe = ThreadProbe()
    try:
        rein2_tiers.train("c.yaml", seed=1, out_dir="x", callbacks={"meta": probe})
        after = torch.get_num_threads()
    finally:
        torch.set_num_threads(before)
    api_output = capfd.readouterr().out
    (tmp_path / "x" / "tiny").rename(tmp_path / "api")

    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "2"}  # which decides nothing
    cli = subprocess.run(
        [*_rein2(), "train", "c.yaml", "--seed", "1", "--out", "x"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert cli.returncode == 0, cli.stderr

    assert probe.seen == {1} and after == 2  # train.torch_threads: 1 during the run, restored after
    assert "total_timesteps" not in api_output + cli.stdout  # no SB3 table from either by default
    assert_same_files(tmp_path / "x" / "tiny", tmp_path / "api")


def test_torch_threads_is_a_checked_run_setting(tmp_path: Path) -> None:
    """A bad count is one ConfigError naming the key, before any run directory is made."""
    data = tiny_dict()
    data["train"]["torch_threads"] = 0
    with pytest.raises(rein2_tiers.ConfigError, match=r"train\.torch_threads"):
        rein2_tiers.train(data, out_dir=tmp_path)
    with pytest.raises(rein2_tiers.ConfigError, match=r"seed"):
        rein2_tiers.train(tiny_dict(), seed=-1, out_dir=tmp_path)
    assert list(tmp_path.iterdir()) == []
