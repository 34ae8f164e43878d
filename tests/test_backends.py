"""Every backend returns the serial backend's returns and steps, bit for bit.

The vector backend batches episodes, and stacks jobs into populations; BLAS rounds a row of a
batched product differently depending on the batch, so the forward pass takes one product per
row (``forward.matmul_rows``), and these tests compare bytes, not values within a tolerance.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rein2_tiers.config.schema import EnvConfig
from rein2_tiers.errors import EvaluationError
from rein2_tiers.evaluation.base import EvalJob, EvalResult
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.evaluation.vector import VectorBackend
from rein2_tiers.learners.forward import MLPSpec

# (obs dim, actions, hidden layers): Acrobot's narrow net ends some episodes early.
DISCRETE = {"CartPole-v1": (4, 2, (32, 32)), "Acrobot-v1": (6, 3, (8,)), "MountainCar-v0": (2, 3, (32, 32))}


def _spec(obs: int, out: int, hidden: tuple[int, ...] = (32, 32), head: str = "argmax") -> MLPSpec:
    sizes = (obs, *hidden, out)
    low, high = ((-2.0,) * out, (2.0,) * out) if head != "argmax" else ((), ())
    activation = "relu" if head == "argmax" else "tanh"
    return MLPSpec(tuple(itertools.pairwise(sizes)), activation, head, low, high)  # type: ignore[arg-type]


def _jobs(env_id: str, spec: MLPSpec, n_jobs: int, episodes: int, seed: int = 0) -> list[EvalJob]:
    """Jobs with different weights (scale 1: policies that end episodes at different times) and seeds."""
    rng = np.random.default_rng(seed)
    return [
        EvalJob(
            EnvConfig(id=env_id),
            spec,
            rng.normal(0, 1, spec.n_weights).astype(np.float32),
            tuple(int(s) for s in rng.integers(0, 2**31 - 1, episodes)),
            f"agent{p}",
        )
        for p in range(n_jobs)
    ]


def _assert_same(got: list[EvalResult], want: list[EvalResult]) -> None:
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        assert g.returns.dtype == w.returns.dtype and g.returns.tobytes() == w.returns.tobytes(), (g, w)
        assert g.steps == w.steps


@pytest.mark.parametrize("env_id", list(DISCRETE))
def test_vector_equals_serial_single_and_population(env_id: str) -> None:
    obs, actions, hidden = DISCRETE[env_id]
    spec = _spec(obs, actions, hidden)
    jobs = _jobs(env_id, spec, n_jobs=4, episodes=3)
    serial = SerialBackend().evaluate(jobs)
    vector = VectorBackend()
    _assert_same(vector.evaluate(jobs), serial)
    _assert_same([vector.evaluate([job])[0] for job in jobs], serial)


def _balancers(n_jobs: int, episodes: int, seed: int) -> list[EvalJob]:
    """Noisy linear CartPole controllers: some fall at once, some balance for all 500 steps."""
    spec = MLPSpec(((4, 2),), "relu", "argmax")
    rng = np.random.default_rng(seed)
    jobs = []
    for p in range(n_jobs):
        push = np.array([0.0, 0.0, 1.0, 0.5]) + rng.normal(0, 0.4, 4)  # q(right) - q(left)
        flat = np.concatenate([-push / 2, push / 2, [0.0, 0.0]]).astype(np.float32)
        seeds = tuple(int(s) for s in rng.integers(0, 2**31 - 1, episodes))
        jobs.append(EvalJob(EnvConfig(id="CartPole-v1"), spec, flat, seeds, f"balancer{p}"))
    return jobs


def test_population_whose_episodes_and_agents_end_at_different_times() -> None:
    jobs = _balancers(6, 4, seed=0)
    serial = SerialBackend().evaluate(jobs)
    lengths = np.concatenate([r.returns for r in serial])
    assert lengths.min() < 50 and lengths.max() == 500 and len(set(lengths)) > 8
    vector = VectorBackend()
    _assert_same(vector.evaluate(jobs), serial)
    _assert_same([vector.evaluate([job])[0] for job in jobs], serial)


def test_reused_buffers_give_fresh_results() -> None:
    """Cached networks are refilled per call: A, B, A again equals A."""
    a, b = _balancers(5, 3, seed=1), _balancers(5, 3, seed=2)
    vector = VectorBackend()
    first = vector.evaluate(a)
    vector.evaluate(b)
    _assert_same(vector.evaluate(a), first)
    _assert_same(first, SerialBackend().evaluate(a))


def test_mixed_call_keeps_job_order() -> None:
    """Jobs of different envs, nets and episode counts in one call: grouped, answered in order."""
    jobs = [
        *_jobs("CartPole-v1", _spec(4, 2), 2, 3, seed=3),
        *_jobs("MountainCar-v0", _spec(2, 3, (16,)), 1, 2, seed=4),
        *_jobs("CartPole-v1", _spec(4, 2), 2, 1, seed=5),  # one episode: single rows
        *_jobs("CartPole-v1", _spec(4, 2, (8,)), 1, 3, seed=6),  # a narrow hidden layer
    ]
    order = [4, 0, 5, 2, 1, 3]
    jobs = [jobs[i] for i in order]
    _assert_same(VectorBackend().evaluate(jobs), SerialBackend().evaluate(jobs))


def test_box_actions_through_the_gymnasium_fallback() -> None:
    """Pendulum has no numpy batch: a PPO-style tanh/clip actor through GymEpisodeBatch."""
    env_id = "Pendulum-v1"
    spec = _spec(3, 1, (16,), head="clip")
    jobs = [
        EvalJob(
            EnvConfig(id=env_id, kwargs={"max_episode_steps": 30}), j.spec, j.weights * 0.3, j.seeds, j.name
        )
        for j in _jobs(env_id, spec, 3, 2)
    ]
    serial = SerialBackend().evaluate(jobs)
    _assert_same(VectorBackend().evaluate(jobs), serial)
    _assert_same(VectorBackend().evaluate(jobs[1:2]), serial[1:2])


def test_forward_rows_do_not_depend_on_the_batch() -> None:
    """The property everything above rests on: a row's bits are the same in any batch."""
    rng = np.random.default_rng(0)
    for spec in (
        _spec(4, 2, (64, 64)),
        _spec(6, 3, (256,)),
        _spec(3, 1, (16,), head="clip"),
        _spec(4, 3, (8,)),
    ):
        flats = rng.normal(0, 0.5, (3, spec.n_weights)).astype(np.float32)
        obs = rng.normal(0, 1, (3, 50, spec.layers[0][0])).astype(np.float32)
        alone = np.stack(
            [
                np.concatenate([spec.act(f, o[i : i + 1]) for i in range(50)])
                for f, o in zip(flats, obs, strict=True)
            ]
        )
        for start, rows in ((0, 1), (0, 2), (5, 2), (3, 7), (9, 16), (0, 50)):
            part = slice(start, start + rows)  # a row's place in the batch must not matter either
            stacked = spec.forward(spec.unpack_stack(flats), obs[:, part])
            assert stacked.tobytes() == alone[:, part].tobytes()
            assert spec.act(flats[1], obs[1, part]).tobytes() == alone[1, part].tobytes()


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_nan_actions_name_the_agent_in_a_population() -> None:
    spec = MLPSpec(((3, 16), (16, 1)), "relu", "clip", (-2.0,), (2.0,))
    jobs = _jobs("Pendulum-v1", spec, 3, 2)
    broken = np.zeros(spec.n_weights, np.float32)
    broken[: 3 * 16 + 16] = 3e38  # first layer overflows to inf, and inf * 0 in the next is NaN
    jobs[1] = EvalJob(jobs[1].env, spec, broken, jobs[1].seeds, "broken")
    for backend in (SerialBackend(), VectorBackend()):
        with pytest.raises(EvaluationError, match="'broken' produced NaN"):
            backend.evaluate(jobs)
