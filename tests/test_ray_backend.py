"""The ray backend: same returns as the serial reference, survives dying workers, clear when missing.

One local Ray instance (2 workers) serves the whole module; the tests that need it carry the
``ray`` marker. The missing-Ray and chunking tests need no Ray and stay unmarked, so they
also run where Ray is not installed (``-m "not ray"``).
"""

from __future__ import annotations

import os
import signal
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import yaml

from rein2_tiers.config import RunConfig, parse_config
from rein2_tiers.config.schema import EnvConfig, LearnerConfig
from rein2_tiers.errors import ConfigError, EvaluationError
from rein2_tiers.evaluation import make_backend
from rein2_tiers.evaluation.base import EvalJob, EvalResult
from rein2_tiers.evaluation.ray import RayBackend, balanced_chunks, import_ray
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.learners.sb3 import SB3Learner, build_model
from rein2_tiers.wiring import build_system

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "tiny_two_tier.yaml"


@pytest.fixture(scope="module")
def backend() -> Iterator[RayBackend]:
    """A real local Ray with two workers for the whole module; shut down (and checked) after."""
    ray = pytest.importorskip("ray")
    assert not ray.is_initialized(), "another test left Ray running"
    backend = RayBackend(num_workers=2)
    yield backend
    backend.close()
    assert not ray.is_initialized()


def make_jobs(env_id: str, n: int, episodes: int, seed: int, **env_kwargs: Any) -> list[EvalJob]:
    """``n`` random-weight DQN agents for ``env_id``, each with its own episode seeds."""
    env = gym.make(env_id)
    learner = SB3Learner(build_model(LearnerConfig(algo="dqn", net_arch=[16]), env, seed, leaf=True))
    env.close()
    rng = np.random.default_rng(seed)
    return [
        EvalJob(
            EnvConfig(id=env_id, kwargs=env_kwargs),
            learner.spec,
            learner.get_flat() + rng.normal(0.0, 0.5, learner.n_weights).astype(np.float32),
            tuple(int(s) for s in rng.integers(0, 2**31 - 1, episodes)),
            f"{env_id}-{k}",
        )
        for k in range(n)
    ]


def serial(jobs: list[EvalJob]) -> list[EvalResult]:
    backend = SerialBackend()
    try:
        return backend.evaluate(jobs)
    finally:
        backend.close()


def assert_same(got: list[EvalResult], want: list[EvalResult]) -> None:
    """Exact equality of per-episode returns and step counts, job by job."""
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(g.returns, w.returns)
        assert g.steps == w.steps


@pytest.fixture(scope="module")
def long_jobs() -> tuple[list[EvalJob], list[EvalResult]]:
    """Acrobot agents that run to truncation: each worker's chunk takes about a second.

    ``disable_env_checker`` sends them to the plain gymnasium loop (the numpy-vectorised Acrobot
    would finish before the kill lands).
    """
    jobs = make_jobs("Acrobot-v1", 6, 8, seed=7, disable_env_checker=True)
    return jobs, serial(jobs)


def test_balanced_chunks_cover_in_order() -> None:
    for n in range(0, 12):
        for k in range(1, 5):
            chunks = balanced_chunks(n, k)
            assert [i for c in chunks for i in c] == list(range(n))
            assert len(chunks) == min(n, k)
            assert all(len(c) > 0 for c in chunks)
            if chunks:
                assert max(map(len, chunks)) - min(map(len, chunks)) <= 1


def test_missing_ray_gives_install_hint(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(ImportError, match=r"pip install 'rein2_tiers\[ray\]'"):
        import_ray()
    with pytest.raises(ConfigError, match=r"rein2_tiers\[ray\]") as info:
        make_backend("ray")
    assert info.value.path == "evaluation.backend"
    assert "\n" not in str(info.value)


@pytest.mark.ray
def test_same_returns_as_serial(backend: RayBackend) -> None:
    jobs = make_jobs("CartPole-v1", 3, 4, seed=1) + make_jobs("Acrobot-v1", 2, 2, seed=2)
    assert_same(backend.evaluate(jobs), serial(jobs))
    # Again, on the workers' kept envs, and with fewer jobs than workers.
    assert_same(backend.evaluate(jobs[::-1]), serial(jobs[::-1]))
    assert_same(backend.evaluate(jobs[:1]), serial(jobs[:1]))
    assert backend.evaluate([]) == []


@pytest.mark.ray
def test_job_errors_arrive_as_raised(backend: RayBackend) -> None:
    """A job's own EvaluationError reaches the caller as itself (one line for the CLI), not wrapped."""
    spec = MLPSpec(((3, 4), (4, 1)), "relu", "clip", (-2.0,), (2.0,))
    weights = np.full(spec.n_weights, 3e38, np.float32)
    weights[-5:-3] = -3e38  # inf - inf: NaN actions
    job = EvalJob(EnvConfig(id="Pendulum-v1"), spec, weights, (0,), "overflowing")
    with pytest.raises(EvaluationError) as info, np.errstate(all="ignore"):
        backend.evaluate([job])
    assert type(info.value) is EvaluationError
    assert str(info.value) == "generated agent 'overflowing' produced NaN or inf actions"


def kill_by_ray(backend: RayBackend) -> Callable[[], None]:
    ray = import_ray()
    actor = backend.actors[0]
    return lambda: ray.kill(actor)


def kill_by_signal(backend: RayBackend) -> Callable[[], None]:
    ray = import_ray()
    pid = ray.get(backend.actors[0].pid.remote())
    return lambda: os.kill(pid, signal.SIGKILL)


@pytest.mark.ray
@pytest.mark.parametrize("make_kill", [kill_by_ray, kill_by_signal], ids=["ray.kill", "SIGKILL"])
def test_worker_killed_mid_evaluation(
    backend: RayBackend,
    long_jobs: tuple[list[EvalJob], list[EvalResult]],
    make_kill: Callable[[RayBackend], Callable[[], None]],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    jobs, want = long_jobs
    kill = make_kill(backend)
    ray = KillOnFirstWait(backend._ray, kill)
    monkeypatch.setattr(backend, "_ray", ray)  # the kill is synchronised on the event, not on a timer
    replaced = backend.replaced
    got = backend.evaluate(jobs)
    assert ray.killed, "the kill did not happen during the call"
    assert backend.replaced == replaced + 1
    assert_same(got, want)


class KillOnFirstWait:
    """The ``ray`` module as the backend sees it, but the first ``ray.wait`` (every chunk was just
    submitted and none can be done: each takes about a second) kills a worker first."""

    def __init__(self, ray: Any, kill: Callable[[], None]) -> None:
        self._ray, self._kill, self.killed = ray, kill, False

    def __getattr__(self, name: str) -> Any:
        return getattr(self._ray, name)

    def wait(self, *args: Any, **kwargs: Any) -> Any:
        if not self.killed:
            self.killed = True
            self._kill()
        return self._ray.wait(*args, **kwargs)


def wait_dead(actor: Any) -> None:
    """Block until Ray reports the actor dead (``ray.kill`` is asynchronous)."""
    ray = import_ray()
    for _ in range(100):
        try:
            ray.get(actor.pid.remote(), timeout=10)
        except ray.exceptions.RayActorError:
            return
        time.sleep(0.1)
    raise AssertionError("actor still alive")


@pytest.mark.ray
def test_retries_are_bounded(backend: RayBackend, monkeypatch: pytest.MonkeyPatch) -> None:
    ray = import_ray()
    jobs = make_jobs("CartPole-v1", 2, 2, seed=3)
    dead = backend.actors[1]
    ray.kill(dead)
    wait_dead(dead)
    monkeypatch.setattr(backend, "max_retries", 0)
    with pytest.raises(EvaluationError, match="died 1 times"):
        backend.evaluate(jobs)
    monkeypatch.undo()
    # The dead worker was replaced on the way out: the backend still works.
    assert_same(backend.evaluate(jobs), serial(jobs))


@pytest.mark.ray
def test_close_leaves_a_ray_it_did_not_start(backend: RayBackend) -> None:
    ray = import_ray()
    guest = RayBackend(num_workers=1)
    (actor,) = guest.actors
    guest.close()
    assert ray.is_initialized()
    wait_dead(actor)
    jobs = make_jobs("CartPole-v1", 2, 2, seed=4)
    assert_same(backend.evaluate(jobs), serial(jobs))


def two_leaf_config() -> RunConfig:
    """tiny_two_tier.yaml with a second (Acrobot) leaf, so a meta-step's jobs use both workers."""
    data = yaml.safe_load(CONFIG.read_text())
    data["hierarchy"]["nodes"].append(
        {"id": "inner2", "learner": {"algo": "dqn", "net_arch": [16]}, "env": "Acrobot-v1"}
    )
    data["hierarchy"]["edges"].append(
        {"parent": "meta", "child": "inner2", "strategy": {"name": "random", "fraction": 0.05}}
    )
    data["evaluation"]["episodes"] = 2
    return parse_config(data)


@pytest.mark.ray
def test_outer_env_rewards_match_serial(backend: RayBackend) -> None:
    cfg = two_leaf_config()
    reference = build_system(cfg, SerialBackend())
    distributed = build_system(cfg, backend)
    ref_env, ray_env = reference.outer_envs["meta"], distributed.outer_envs["meta"]
    ref_env.reset(seed=11)
    ray_env.reset(seed=11)
    rng = np.random.default_rng(0)
    for _ in range(3):
        action = rng.uniform(-1, 1, ref_env.action_space.shape).astype(np.float32)
        ref_obs, ref_reward, *_, ref_info = ref_env.step(action)
        ray_obs, ray_reward, *_, ray_info = ray_env.step(action)
        assert ray_reward == ref_reward
        assert ray_info["scores"] == ref_info["scores"]
        assert ray_info["inner_steps"] == ref_info["inner_steps"]
        np.testing.assert_array_equal(ray_obs, ref_obs)
    reference.close()  # not distributed.close(): the module's backend outlives this test


@pytest.mark.ray
def test_yaml_backend_ray_trains(backend: RayBackend, tmp_path: Path) -> None:
    """``evaluation: {backend: ray, num_workers: 1}`` in a config: joins the running Ray, trains, exports."""
    from rein2_tiers.run import train

    data = yaml.safe_load(CONFIG.read_text())
    data["evaluation"].update(backend="ray", num_workers=1)
    data["train"].update(meta_steps=8, progress_bar=False)
    result = train(parse_config(data), out_dir=tmp_path)
    assert result.meta_steps == 8 and (tmp_path / "tiny_two_tier" / "prepared" / "inner.zip").exists()
    assert backend.evaluate(make_jobs("CartPole-v1", 1, 1, seed=0))  # the module's Ray is still up


@pytest.mark.ray
def test_train_leaves_a_backend_passed_in_open(backend: RayBackend, tmp_path: Path) -> None:
    """``train(backend=...)`` uses the caller's backend and leaves it to the caller to close."""
    from rein2_tiers.run import train

    data = yaml.safe_load(CONFIG.read_text())
    data["train"].update(meta_steps=4, progress_bar=False)
    train(parse_config(data), out_dir=tmp_path, backend=backend)
    assert backend.evaluate(make_jobs("CartPole-v1", 1, 1, seed=0))
