"""The measuring side of :mod:`rein2_tiers.bench.eval_throughput`: the grid's settings, its cells, the agents,
best-of timing, and the bound (env-only replay plus the bare forward pass).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from rein2_tiers.config.schema import EnvConfig, LearnerConfig
from rein2_tiers.evaluation import EvalJob
from rein2_tiers.inner.batch import EpisodeBatch
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.learners.sb3 import SB3Learner, build_model

ENVS = ("CartPole-v1", "Acrobot-v1", "MountainCar-v0")
NETS = ((64, 64), (256, 256))
EPISODES = (10, 100)
POPULATIONS = (1, 64)
CAP = 0.4  # seconds of naive / serial / one-call-per-agent stepping per measurement
MIN_TIME = 0.3  # a measurement repeats (best of up to 100) until it has taken this long
CELL_BUDGET = 2.0  # seconds of alternating bound / backend rounds per grid cell (at least one round)


@dataclass
class Cell:
    """One row of the grid: steps/s per backend, and the bound's parts."""

    env: str
    net: tuple[int, ...]
    episodes: int
    population: int
    steps: int = 0
    rates: dict[str, float] = field(default_factory=dict)
    bound_env_s: float = 0.0
    bound_forward_s: float = 0.0
    batch_s: float = 0.0  # the batched backend (vector at P = 1, population at P > 1)

    @property
    def bound_rate(self) -> float:
        return self.steps / (self.bound_env_s + self.bound_forward_s)

    @property
    def x_bound(self) -> float:
        return self.batch_s / (self.bound_env_s + self.bound_forward_s)


# -- agents -------------------------------------------------------------------------------
def agents(env_id: str, net: tuple[int, ...], n: int, seed: int = 0) -> tuple[Any, MLPSpec, list[np.ndarray]]:
    """An untrained SB3 DQN (agent 0) and n-1 more drawn like torch's default Linear init."""
    model = build_model(LearnerConfig(algo="dqn", net_arch=list(net)), gym.make(env_id), seed, leaf=True)
    learner = SB3Learner(model)
    rng = np.random.default_rng(seed)
    weights = [learner.get_flat()]
    for _ in range(n - 1):
        parts = []
        for fan_in, fan_out in learner.spec.layers:
            bound = 1.0 / np.sqrt(fan_in)
            parts += [rng.uniform(-bound, bound, fan_in * fan_out), rng.uniform(-bound, bound, fan_out)]
        weights.append(np.concatenate(parts).astype(np.float32))
    return model, learner.spec, weights


def jobs_for(env_id: str, spec: MLPSpec, weights: Sequence[np.ndarray], episodes: int) -> list[EvalJob]:
    return [
        EvalJob(EnvConfig(id=env_id), spec, w, tuple(range(p * episodes, (p + 1) * episodes)), f"agent{p}")
        for p, w in enumerate(weights)
    ]


# -- timing -------------------------------------------------------------------------------
def best_time(fn: Callable[[], object], min_time: float = MIN_TIME, reps: int = 100) -> float:
    """Best of up to ``reps`` runs, stopping once ``min_time`` has been spent (others share the cores)."""
    times: list[float] = []
    while len(times) < reps and sum(times) < min_time:
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def interleaved_best(fns: Sequence[Callable[[], object]], budget: float = CELL_BUDGET) -> list[float]:
    """Best time of each fn, measured in alternating rounds until ``budget`` seconds are spent.

    Other processes share the cores; alternating gives every fn its share of quiet moments,
    so the ratios between them are not skewed by a burst of load during one of them.
    """
    best = [float("inf")] * len(fns)
    start = time.perf_counter()
    for _ in range(10):
        best = [min(b, best_time(fn, min_time=0.05)) for b, fn in zip(best, fns, strict=True)]
        if time.perf_counter() - start >= budget:
            break
    return best


def capped_rate(run_one: Callable[[int], int], count: int, cap: float = CAP) -> float:
    """Steps/s of ``run_one(i)`` (returns its steps) for i = 0, 1, ... until ``cap`` seconds."""
    steps, start = 0, time.perf_counter()
    for i in range(count):
        steps += run_one(i)
        if time.perf_counter() - start >= cap:
            break
    return steps / (time.perf_counter() - start)


def naive_rate(model: Any, env_id: str, seeds: Sequence[int]) -> float:
    """SB3's own loop: ``predict`` one observation at a time on one gymnasium env."""
    env = gym.make(env_id)

    def episode(i: int) -> int:
        obs, _ = env.reset(seed=int(seeds[i]))
        done, steps = False, 0
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, _ = env.step(action)
            done, steps = terminated or truncated, steps + 1
        return steps

    return capped_rate(episode, len(seeds))


# -- the bound ----------------------------------------------------------------------------
class RecordingBatch:
    """An EpisodeBatch that remembers the seeds, actions and active sets it was given."""

    def __init__(self, batch: EpisodeBatch) -> None:
        self.batch, self.num_envs = batch, batch.num_envs
        self.actions: list[np.ndarray] = []
        self.actives: list[np.ndarray] = []
        self.seeds: list[int] = []

    @property
    def active(self) -> np.ndarray:
        return self.batch.active

    def reset(self, seeds: Sequence[int]) -> np.ndarray:
        self.seeds = list(seeds)
        return self.batch.reset(seeds)

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        self.actions.append(np.array(actions))
        self.actives.append(self.batch.active.copy())
        return self.batch.step(actions)

    def close(self) -> None:
        self.batch.close()


def env_replay(rec: RecordingBatch) -> Callable[[], None]:
    """The episodes replayed with their recorded actions: the env's share of the work."""

    def replay() -> None:
        rec.batch.reset(rec.seeds)
        for actions in rec.actions:
            rec.batch.step(actions)

    return replay


def bare_forward(
    spec: MLPSpec, weights: Sequence[np.ndarray], rec: RecordingBatch, episodes: int
) -> Callable[[], None]:
    """Matmul, bias, relu, argmax into preallocated buffers, on every step's live episodes."""
    params = _plain_params(spec, np.stack(weights))
    shapes = [_live_shape(active, episodes, len(weights)) for active in rec.actives]
    plans = {shape: _bare_plan(params, shape) for shape in set(shapes)}
    steps = [plans[shape] for shape in shapes]

    def forward() -> None:
        for layers, q, actions in steps:
            for x, w, b, h, relu in layers:
                np.matmul(x, w, out=h)
                h += b
                if relu:
                    np.maximum(h, 0.0, out=h)
            np.argmax(q, axis=-1, out=actions)

    return forward


def _plain_params(spec: MLPSpec, flat: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Stacked (P, in, out) weights and (P, out) biases, unpadded."""
    out, pos = [], 0
    for i, o in spec.layers:
        w = np.ascontiguousarray(np.swapaxes(flat[:, pos : pos + i * o].reshape(-1, o, i), 1, 2))
        out.append((w, np.ascontiguousarray(flat[:, pos + i * o : pos + i * o + o])))
        pos += i * o + o
    return out


def _live_shape(active: np.ndarray, episodes: int, n_agents: int) -> tuple[int, ...]:
    """(live episodes,) for one agent; (live agents, most live episodes of one) for several."""
    if n_agents == 1:
        return (active.size,)
    counts = np.bincount(active // episodes)
    return (int(np.count_nonzero(counts)), int(counts.max()))


BareLayer = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]  # x, W, b, h, relu?


def _bare_plan(
    params: list[tuple[np.ndarray, np.ndarray]], shape: tuple[int, ...]
) -> tuple[list[BareLayer], np.ndarray, np.ndarray]:
    """Buffers and weight views for one live shape: 2-D for one agent, stacked for several."""
    rng = np.random.default_rng(0)
    x = rng.standard_normal((*shape, params[0][0].shape[1])).astype(np.float32)
    layers = []
    for n, (w, b) in enumerate(params):
        h = np.zeros((*shape, w.shape[-1]), np.float32)
        weight, bias = (w[0], b[0]) if len(shape) == 1 else (w[: shape[0]], b[: shape[0], None, :])
        layers.append((x, weight, bias, h, n < len(params) - 1))
        x = h
    return layers, x, np.zeros(shape, np.int64)
