"""Shared fixtures: tiny configs built in Python, so every test runs in seconds.

The whole session's temporary files (pytest's ``tmp_path`` folders, SB3 logger folders of
models that ``learn`` without a logger, Ray session folders, torch's inductor cache, and
those of subprocesses, via ``TMPDIR``) go in one folder, removed when the session ends:
the suite leaves nothing in ``/tmp``.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import pytest

from rein2_tiers.config import RunConfig, load_config, parse_config

_SESSION_TMP: list[str] = []


def session_tmp() -> str:
    """The session's temporary folder (made by ``pytest_configure``, removed by ``pytest_unconfigure``)."""
    return _SESSION_TMP[0]


def pytest_configure(config: pytest.Config) -> None:
    folder = tempfile.mkdtemp(prefix="r2t-")  # short: Ray's socket paths live below it
    _SESSION_TMP.append(folder)
    os.environ["TMPDIR"] = folder
    os.environ["SB3_LOGDIR"] = os.path.join(folder, "sb3")  # SB3's configure(None) default folder
    tempfile.tempdir = folder


def pytest_unconfigure(config: pytest.Config) -> None:
    for folder in _SESSION_TMP:
        shutil.rmtree(folder, ignore_errors=True)


ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"


def tiny_dict(env: str = "CartPole-v1", backend: str = "vector", meta_algo: str = "ppo") -> dict[str, Any]:
    kwargs = {"n_steps": 8, "batch_size": 8, "n_epochs": 1} if meta_algo == "ppo" else {"n_steps": 4}
    return {
        "name": "tiny",
        "seed": 0,
        "hierarchy": {
            "nodes": [
                {
                    "id": "meta",
                    "learner": {"algo": meta_algo, "net_arch": [16], "kwargs": kwargs},
                    "outer": {"horizon": 4},
                },
                {"id": "inner", "learner": {"algo": "dqn", "net_arch": [16]}, "env": env},
            ],
            "edges": [{"parent": "meta", "child": "inner", "strategy": {"name": "random", "fraction": 0.05}}],
        },
        "evaluation": {"backend": backend, "episodes": 3, "recheck_episodes": 3, "final_episodes": 5},
        "train": {"meta_steps": 16, "checkpoint_every": 8, "log_formats": ["csv"], "progress_bar": False},
    }


@pytest.fixture
def tiny_cfg() -> RunConfig:
    return parse_config(tiny_dict())


@pytest.fixture
def tiny_yaml() -> RunConfig:
    return load_config(CONFIGS / "tiny_two_tier.yaml")
