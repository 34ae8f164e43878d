"""SAC and TD3 meta-learners resume bit-identically: their replay buffer is in the checkpoint.

SIGKILL a few steps after the checkpoint of meta-step 16 (``test_resume.KILLER``), resume, and
compare with an uninterrupted run: the meta-step rows, the SB3 log (losses, entropy coefficient)
and the final weights. The SB3 log and the weights are what tell: without the replay buffer the
meta-step rows of so short a run can still agree while the gradient updates already differ.
"""

from __future__ import annotations

import io
import json
import subprocess
import sys
import zipfile
from pathlib import Path
from typing import Any

import pytest
import torch
from conftest import assert_same_files, tiny_dict
from test_resume import KILLER, _env

from rein2_tiers.config import parse_config
from rein2_tiers.run import train


def _config(algo: str) -> dict[str, Any]:
    data = tiny_dict(meta_algo=algo)
    data["hierarchy"]["nodes"][0]["learner"]["kwargs"] = {
        "learning_starts": 4,
        "buffer_size": 1000,
        "batch_size": 8,
        "train_freq": 2,
    }
    data["train"].update(meta_steps=40, checkpoint_every=8)
    return data


def _weights(run: Path) -> dict[str, torch.Tensor]:
    with zipfile.ZipFile(run / "models" / "meta.zip") as archive:
        return torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_off_policy_resume_after_sigkill_is_bit_identical(algo: str, tmp_path: Path) -> None:
    data = _config(algo)
    whole = train(parse_config(data), out_dir=tmp_path / "whole").run_dir
    proc = subprocess.run(
        [sys.executable, "-c", KILLER, json.dumps(data), str(tmp_path / "killed"), "16", "meta"],
        env=_env(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == -9, proc.stderr[-2000:]
    run = tmp_path / "killed" / "tiny"
    train(parse_config(data), resume=run)
    assert_same_files(run, whole)
    resumed, expected = _weights(run), _weights(whole)
    assert all(torch.equal(resumed[k], expected[k]) for k in expected)
