"""Shared fixtures and helpers, in one place: tiny configs built in Python, a counting backend, CSV rows.

The whole session's temporary files (pytest's ``tmp_path`` folders, SB3 logger folders of
models that ``learn`` without a logger, Ray session folders, torch's inductor cache, and
those of subprocesses, via ``TMPDIR``) go in one folder, removed when the session ends:
the suite leaves nothing in ``/tmp``.
"""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest

from rein2_tiers.config import RunConfig, load_config, parse_config
from rein2_tiers.evaluation import make_backend
from rein2_tiers.evaluation.base import Backend, EvalJob, EvalResult
from rein2_tiers.evaluation.serial import SerialBackend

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


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Start the subprocess of every collected ``@pytest.mark.early(argv)`` test now, in the background."""
    for item in items:
        marker = item.get_closest_marker("early")
        if marker is not None and tuple(marker.args[0]) not in _EARLY:
            _EARLY[tuple(marker.args[0])] = _start(marker.args[0])


def pytest_unconfigure(config: pytest.Config) -> None:
    for proc, _ in _EARLY.values():
        if proc.poll() is None:  # its test never ran (deselected by -x, -k or a Ctrl-C)
            proc.kill()
            proc.wait()
    for folder in _SESSION_TMP:
        shutil.rmtree(folder, ignore_errors=True)


ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
_EARLY: dict[tuple[str, ...], tuple[subprocess.Popen[bytes], Path]] = {}


def _start(argv: Sequence[str]) -> tuple[subprocess.Popen[bytes], Path]:
    out = Path(tempfile.mkstemp(prefix="early-", suffix=".log", dir=session_tmp())[1])
    with open(out, "wb") as sink:
        proc = subprocess.Popen(list(argv), cwd=ROOT, stdout=sink, stderr=subprocess.STDOUT)
    return proc, out


def early_run(argv: Sequence[str]) -> tuple[int, str]:
    """(exit code, stdout + stderr) of ``argv`` run in ROOT: the subprocess a test marked
    ``@pytest.mark.early(argv)`` started at collection, so a slow single-process check (mypy) runs on
    the other core while the suite runs, or started now when it was not."""
    proc, out = _EARLY.pop(tuple(argv), None) or _start(argv)
    code = proc.wait()
    return code, out.read_text()


def tiny_dict(
    env: str | dict[str, Any] = "CartPole-v1", backend: str = "vector", meta_algo: str = "ppo"
) -> dict[str, Any]:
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


@pytest.fixture(scope="module")
def backend():
    """A vector backend shared by one test module (closed after it)."""
    b = make_backend("vector")
    yield b
    b.close()


@pytest.fixture
def tiny_cfg() -> RunConfig:
    return parse_config(tiny_dict())


@pytest.fixture
def tiny_yaml() -> RunConfig:
    return load_config(CONFIGS / "tiny_two_tier.yaml")


class CountingBackend:
    """Wraps a backend (serial by default) and records what it was asked.

    ``calls``: the number of jobs of every ``evaluate`` call; ``steps``: the inner steps of the
    latest job of each name (leaf).
    """

    def __init__(self, inner: Backend | None = None) -> None:
        self.inner: Backend = inner if inner is not None else SerialBackend()
        self.calls: list[int] = []
        self.steps: dict[str, int] = {}

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        results = self.inner.evaluate(jobs)
        self.calls.append(len(jobs))
        for job, result in zip(jobs, results, strict=True):
            self.steps[job.name] = result.steps
        return results

    def close(self) -> None:
        self.inner.close()


def read_csv(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV log (``meta_steps/progress.csv`` or an SB3 ``progress.csv``)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def meta_rows(run_dir: Path) -> list[dict[str, str]]:
    """The rows of a run's ``meta_steps/progress.csv``."""
    return read_csv(run_dir / "meta_steps" / "progress.csv")


def bench_script(name: str) -> Any:
    """Import ``benchmarks/<name>.py`` as module ``name`` (they are scripts, not a package)."""
    import importlib.util
    import sys

    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # so its dataclasses and pickled functions find their module
    spec.loader.exec_module(module)
    return module


def replayed_mean(prepared: Any) -> float:
    """A prepared agent's zip scored by SB3 alone (``DQN.load`` + ``evaluate_policy``), one episode per
    recorded seed: what the run reported as its mean, if the zip is the agent that was scored."""
    import gymnasium as gym
    import numpy as np
    from stable_baselines3 import DQN
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv

    model = DQN.load(prepared.path, device="cpu")
    returns = []
    for seed in prepared.seeds:
        venv = DummyVecEnv([lambda: gym.make(prepared.env_id)])
        venv.seed(seed)
        kwargs = {"n_eval_episodes": 1, "deterministic": True, "return_episode_rewards": True}
        r, _ = evaluate_policy(model, venv, **kwargs)
        returns.append(r[0])
    return float(np.mean(returns))
