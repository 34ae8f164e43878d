"""Shared fixtures and helpers, in one place: tiny configs built in Python, a counting backend, CSV rows.

The whole session's temporary files (pytest's ``tmp_path`` folders, SB3 logger folders of
models that ``learn`` without a logger, Ray session folders, torch's inductor cache, and
those of subprocesses, via ``TMPDIR``) go in one folder, removed when the session ends:
the suite leaves nothing in ``/tmp``.

The suite runs on two pytest-xdist workers (``-n 2 --dist loadgroup`` in pyproject's ``addopts``;
``-n 0`` runs it in this one process, as ``--pdb`` needs). Each worker's folder lies in the
controller's, which removes them all. What may not run on both workers at once, or costs twice when
it does, is kept on one worker (``pytest_collection_modifyitems``).
"""

from __future__ import annotations

import csv
import os
import re
import shutil
import subprocess
import tempfile
import tomllib
from collections.abc import Sequence
from importlib.metadata import PackageNotFoundError, version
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


def _worker() -> str | None:
    """This process's pytest-xdist worker id (``gw0``, ``gw1``), None in the controller or a ``-n 0`` run."""
    return os.environ.get("PYTEST_XDIST_WORKER")


def pytest_configure(config: pytest.Config) -> None:
    # short: Ray's socket paths live below it. A worker inherits the controller's TMPDIR, so its
    # folder lies in the controller's and goes with it, even when the worker itself dies.
    folder = tempfile.mkdtemp(prefix=f"{_worker()}-" if _worker() else "r2t-")
    _SESSION_TMP.append(folder)
    os.environ["TMPDIR"] = folder
    os.environ["SB3_LOGDIR"] = os.path.join(folder, "sb3")  # SB3's configure(None) default folder
    tempfile.tempdir = folder


def pytest_report_header(config: pytest.Config) -> str:
    """The resolved versions of the main dependencies, first in the output (which build ran the tests)."""
    return _dependency_versions()


def pytest_sessionstart(session: pytest.Session) -> None:
    """``pytest -q`` (the README's command) shows no header: say the versions there too."""
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None and session.config.getoption("verbose") < 0:
        reporter.write_line(_dependency_versions())


def _dependency_versions() -> str:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    found = []
    for requirement in project["dependencies"]:
        name = re.split(r"[\s<>=!~;\[(]", requirement, maxsplit=1)[0]
        try:
            found.append(f"{name} {version(name)}")
        except PackageNotFoundError:
            found.append(f"{name} (not installed)")
    return "dependencies: " + ", ".join(found)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """In one process: start the subprocess of every collected ``@pytest.mark.early(argv)`` test now,
    in the background, so it runs on the other core while the suite runs.

    In an xdist worker (each worker collects every test; the controller hands each test to one):
    start nothing (a test's subprocess starts when it runs, ``early_run``, on its worker's core);
    the ``ray`` tests form one group, run by one worker one after another (each starts a real Ray
    of two CPUs); the tests of a module that share a module-scoped fixture form the module's group,
    so the fixture is built once; the early, then the slow tests come first, so the workers end
    together instead of one waiting for the other's last long test. Every worker sorts alike.
    """
    if _worker() is None:
        for item in items:
            marker = item.get_closest_marker("early")
            if marker is not None and tuple(marker.args[0]) not in _EARLY:
                _EARLY[tuple(marker.args[0])] = _start(marker.args[0])
        return
    for item in items:
        if item.get_closest_marker("ray") is not None:
            item.add_marker(pytest.mark.xdist_group("ray"))
        elif _uses_a_module_fixture(item):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
    items.sort(key=lambda i: (i.get_closest_marker("early") is None, i.get_closest_marker("slow") is None))


def _uses_a_module_fixture(item: pytest.Item) -> bool:
    fixtures = getattr(item, "_fixtureinfo", None)
    if fixtures is None:
        return False
    return any(d.scope == "module" for defs in fixtures.name2fixturedefs.values() for d in defs)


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


WALL_CLOCK_FIELD = "wall_time"
"""The one field of a run's files that is wall-clock (``result.json``); every other byte is the run's."""


def run_files(run_dir: Path, skip: Sequence[str] = ()) -> dict[str, bytes]:
    """A run directory's CSVs, ``config.json`` and ``result.json`` (less its ``wall_time``), as bytes.

    Two runs of one config and seed, however started (API, CLI, resumed), must give equal dicts.
    The run directory's own path in ``result.json`` (prepared-agent paths) reads ``RUN``; ``skip``
    names files to leave out.
    """
    files = {str(p.relative_to(run_dir)): p.read_bytes() for p in sorted(run_dir.rglob("*.csv"))}
    files["config.json"] = (run_dir / "config.json").read_bytes()
    result = (run_dir / "result.json").read_bytes().replace(str(run_dir).encode(), b"RUN")
    wall = rb'\n  "' + WALL_CLOCK_FIELD.encode() + rb'": [0-9.e+-]+,'
    files["result.json"], found = re.subn(wall, b"", result)
    assert found == 1, f"result.json has no {WALL_CLOCK_FIELD} line to leave out"
    return {name: data for name, data in files.items() if name not in skip}


def assert_same_files(run: Path, expected: Path, skip: Sequence[str] = ()) -> None:
    """``run`` wrote exactly ``expected``'s bytes (the differing files are named)."""
    got, want = run_files(run, skip), run_files(expected, skip)
    assert sorted(got) == sorted(want)
    differ = [name for name in want if got[name] != want[name]]
    assert not differ, f"{run} and {expected} differ in {differ}"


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
