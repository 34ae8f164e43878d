"""The faster MountainCar path changes no result: in-place physics, merged re-checks, their seeds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import CountingBackend, meta_rows, tiny_dict

from rein2_tiers.config import parse_config
from rein2_tiers.config.schema import EnvConfig
from rein2_tiers.evaluation.base import EvalJob
from rein2_tiers.evaluation.prefetch import PrefetchBackend
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.evaluation.vector import VectorBackend
from rein2_tiers.inner.batch import lowest_return
from rein2_tiers.inner.physics import MountainCarInPlace, mountain_car_step
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.run import train
from rein2_tiers.training.tracker import BestTracker

SPEC = MLPSpec(((2, 16), (16, 3)), "relu", "argmax")
ENV = EnvConfig(id="MountainCar-v0")


def _job(seed: int, seeds: tuple[int, ...], name: str = "inner") -> EvalJob:
    weights = np.random.default_rng(seed).normal(0, 1, SPEC.n_weights).astype(np.float32)
    return EvalJob(ENV, SPEC, weights, seeds, name)


@pytest.mark.parametrize("goal_velocity", [0.0, 0.01])
def test_in_place_mountain_car_step_is_bit_identical(goal_velocity: float) -> None:
    rng = np.random.default_rng(0)
    n = 4000  # positions and velocities across the whole box: walls, clips and the goal all happen
    state = np.stack((rng.uniform(-1.25, 0.65, n), rng.uniform(-0.08, 0.08, n)))
    state[:, :3] = [[-1.2, -1.19, 0.5], [-0.07, -0.001, 0.0]]
    stepper = MountainCarInPlace(n + 5, goal_velocity=goal_velocity)
    for _ in range(3):
        actions = rng.integers(0, 3, n)
        want, want_reward, want_done = mountain_car_step(state, actions, goal_velocity=goal_velocity)
        got = state.copy()
        reward, done = stepper.step(got, actions)
        assert got.tobytes() == want.tobytes()
        assert reward.tobytes() == want_reward.tobytes() and done.tobytes() == want_done.tobytes()
        assert done.any() and not reward.flags.writeable
        state = want


def test_lowest_return() -> None:
    assert lowest_return("MountainCar-v0", {}) == -200.0
    assert lowest_return("MountainCar-v0", {"max_episode_steps": 50, "goal_velocity": 0.1}) == -50.0
    assert lowest_return("Acrobot-v1", {}) == -500.0
    assert lowest_return("MountainCar-v0", {"max_episode_steps": -1}) == -math.inf
    assert lowest_return("CartPole-v1", {}) == -math.inf


@pytest.mark.parametrize("inner", [VectorBackend, SerialBackend])
def test_merged_recheck_equals_separate_evaluations(inner: type) -> None:
    screens = [_job(p, (1, 2, 3)) for p in range(3)]
    rechecks = [(10 + p, 20 + p, 30 + p, 40 + p) for p in range(3)]
    want = inner().evaluate(screens) + inner().evaluate(
        [EvalJob(ENV, SPEC, j.weights, s, j.name) for j, s in zip(screens, rechecks, strict=True)]
    )
    counting = CountingBackend(inner())
    backend = PrefetchBackend(counting)
    backend.expect("inner", rechecks)
    got = backend.evaluate(screens)
    assert counting.calls == [3]  # one call, its jobs carrying 3 + 4 episodes each
    for j, s in zip(screens, rechecks, strict=True):  # served from memory, in any order
        got += backend.evaluate([EvalJob(ENV, SPEC, j.weights.copy(), s, j.name)])
    assert counting.calls == [3] and backend.hits == 3
    for g, w in zip(got, want, strict=True):
        assert g.returns.tobytes() == w.returns.tobytes() and g.steps == w.steps
        assert g.lengths is not None and int(g.lengths.sum()) == g.steps


def test_only_exact_matches_are_served() -> None:
    counting = CountingBackend(VectorBackend())
    backend = PrefetchBackend(counting)
    job = _job(0, (1, 2))
    backend.expect("inner", [(5, 6)])
    backend.evaluate([job])
    other = job.weights.copy()
    other[0] = np.nextafter(other[0], np.float32(np.inf))
    backend.evaluate([EvalJob(ENV, SPEC, other, (5, 6), "inner")])  # other weights
    backend.evaluate([EvalJob(ENV, SPEC, job.weights, (5, 7), "inner")])  # other seeds
    backend.evaluate([EvalJob(ENV, SPEC, job.weights, (5, 6), "other")])  # another leaf
    assert backend.hits == 0 and counting.calls == [1, 1, 1, 1]
    backend.evaluate([EvalJob(ENV, SPEC, job.weights, (5, 6), "inner")])
    assert backend.hits == 1 and counting.calls == [1, 1, 1, 1]
    backend.evaluate([job])  # the expectation was for one call only
    assert counting.steps["inner"] == backend.evaluate([_job(0, (1, 2))])[0].steps


def test_upcoming_rechecks_are_the_seeds_the_tracker_draws() -> None:
    tracker = BestTracker("inner", ENV, SPEC, 4, np.random.default_rng(7), floor=-200.0)
    peeked = tracker.upcoming_rechecks(3)
    assert peeked == tracker.upcoming_rechecks(3)  # peeking draws nothing
    assert [tracker.fresh_seeds(4) for _ in range(3)] == peeked
    tracker.best_screen = -200.0
    assert len(tracker.upcoming_rechecks(1)) == 1
    tracker.best_screen = -199.0  # a screen of -200 would not be re-checked any more
    assert tracker.upcoming_rechecks(1) == []


def _mountaincar(n_envs: int) -> dict:
    data = tiny_dict(env="MountainCar-v0")
    data["train"]["meta_steps"] = 24
    data["train"]["n_envs"] = n_envs
    return data


@pytest.mark.parametrize("n_envs", [1, 3])
def test_training_with_prefetch_logs_what_it_logged_without(n_envs, tmp_path, monkeypatch) -> None:
    cfg = parse_config(_mountaincar(n_envs))
    counting = CountingBackend(VectorBackend())
    fast = train(cfg, out_dir=tmp_path / "fast", backend=counting)
    monkeypatch.setattr(PrefetchBackend, "expect", lambda self, name, seeds: None)
    counting_off = CountingBackend(VectorBackend())
    plain = train(cfg, out_dir=tmp_path / "plain", backend=counting_off)
    strip = lambda rows: [{k: v for k, v in r.items() if not k.startswith("time")} for r in rows]  # noqa: E731
    assert strip(meta_rows(fast.run_dir)) == strip(meta_rows(plain.run_dir))
    assert fast.leaves["inner"].mean == plain.leaves["inner"].mean
    assert len(counting.calls) < len(counting_off.calls)  # the re-checks did merge
