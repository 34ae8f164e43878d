"""Evaluation throughput of generated agents: every backend against naive SB3 and the bound.

    python benchmarks/eval_throughput.py            # full grid, < 5 min on 2 cores
    python benchmarks/eval_throughput.py --quick    # [64, 64], N = 10 only
    python benchmarks/eval_throughput.py --json out.json

Inner-env steps per second for untrained DQN Q-networks, per env x net x N (episodes per
agent) x P (agents evaluated together):

* naive: SB3 ``DQN.predict`` on one ``gymnasium.make`` env, an episode at a time;
* serial: ``SerialBackend``; vector: ``VectorBackend``, one ``evaluate`` call per agent;
* population: ``VectorBackend`` over all P agents in one call (stacked weights);
* ray: ``RayBackend`` with 2 workers, all P agents in one call;
* bound: the same episode batch stepped with the actions the agents took (so every episode
  ends when it did) and no policy, plus the bare forward pass (matmul, bias, relu, argmax into
  preallocated buffers) on the same live episodes at every step: 2-D at P = 1, stacked
  per-agent weights over the live agents at P > 1. ``x bound`` = backend time / bound time.

naive and serial step one episode at a time, so their rate does not depend on N or P: they
run once per env x net for ``CAP`` seconds. Also: gymnasium's ``SyncVectorEnv`` against the
numpy vector envs at 100 envs, the peak memory of evaluating 64 [256, 256] agents, and
end-to-end meta-steps per second of the two-tier PPO configs with each backend (the three-tier
factory's rollouts: benchmarks/factory_throughput.py). numpy, torch and Ray workers run
single-threaded (the issue's figures are per core).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
ROOT = Path(__file__).resolve().parents[1]

import argparse
import json
import subprocess
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from rein2_tiers.config import load_config
from rein2_tiers.config.schema import EnvConfig, LearnerConfig, RunConfig
from rein2_tiers.evaluation import Backend, EvalJob
from rein2_tiers.evaluation.episodes import run_population
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.evaluation.vector import VectorBackend
from rein2_tiers.inner.batch import EpisodeBatch, make_episode_batch
from rein2_tiers.inner.vector_env import AcrobotVectorEnv, MountainCarVectorEnv
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.learners.sb3 import SB3Learner, build_model
from rein2_tiers.run import train

ENVS = ("CartPole-v1", "Acrobot-v1", "MountainCar-v0")
NETS = ((64, 64), (256, 256))
EPISODES = (10, 100)
POPULATIONS = (1, 64)
CAP = 0.4  # seconds of naive / serial / one-call-per-agent stepping per measurement
MIN_TIME = 0.3  # a measurement repeats (best of up to 100) until it has taken this long
CELL_BUDGET = 2.0  # seconds of alternating bound / backend rounds per grid cell (at least one round)

torch.set_num_threads(1)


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
        self.batch, self.actions, self.actives = batch, [], []
        self.num_envs, self.seeds = batch.num_envs, []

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


# -- the grid -----------------------------------------------------------------------------
def measure_cell(
    env_id: str,
    net: tuple[int, ...],
    episodes: int,
    population: int,
    weights: Sequence[np.ndarray],
    spec: MLPSpec,
    backends: dict[str, Backend],
) -> Cell:
    """Every batched backend on P agents x N episodes, and the bound of the same work."""
    weights = weights[:population]
    jobs = jobs_for(env_id, spec, weights, episodes)
    cell = Cell(env_id, net, episodes, population)
    rec = RecordingBatch(make_episode_batch(env_id, {}, population * episodes))
    cell.steps = sum(r.steps for r in run_population(rec, jobs))
    vector = backends["vector"]
    cell.bound_env_s, cell.bound_forward_s, cell.batch_s = interleaved_best(
        [env_replay(rec), bare_forward(spec, weights, rec, episodes), lambda: vector.evaluate(jobs)]
    )
    if population == 1:
        cell.rates["vector"] = cell.steps / cell.batch_s
    else:
        cell.rates["vector"] = capped_rate(lambda i: vector.evaluate([jobs[i]])[0].steps, len(jobs))
        cell.rates["population"] = cell.steps / cell.batch_s
    if "ray" in backends:
        cell.rates["ray"] = cell.steps / best_time(lambda: backends["ray"].evaluate(jobs))
    return cell


def serial_rates(
    env_id: str, model: Any, spec: MLPSpec, weights: np.ndarray, rounds: int = 2
) -> dict[str, float]:
    """naive and serial on agent 0 (the SB3 model's own weights), same seeds, best of alternating rounds."""
    seeds = list(range(200))
    serial = SerialBackend()
    jobs = [EvalJob(EnvConfig(id=env_id), spec, weights, (s,)) for s in seeds]
    rates: dict[str, float] = {"naive": 0.0, "serial": 0.0}
    for _ in range(rounds):
        rates["naive"] = max(rates["naive"], naive_rate(model, env_id, seeds))
        rates["serial"] = max(
            rates["serial"], capped_rate(lambda i: serial.evaluate([jobs[i]])[0].steps, len(jobs))
        )
    return rates


def grid(
    nets: Sequence[tuple[int, ...]], episodes: Sequence[int], backends: dict[str, Backend]
) -> list[Cell]:
    cells = []
    for env_id in ENVS:
        for net in nets:
            model, spec, weights = agents(env_id, net, max(POPULATIONS))
            base = serial_rates(env_id, model, spec, weights[0])
            for n in episodes:
                for p in POPULATIONS:
                    cell = measure_cell(env_id, net, n, p, weights, spec, backends)
                    cell.rates.update(base)
                    cells.append(cell)
                    print(f"  measured {env_id} {list(net)} N={n} P={p}", file=sys.stderr)
    return cells


# -- vector envs, memory, end to end ------------------------------------------------------
def sync_vs_numpy(n: int = 100, steps: int = 300) -> dict[str, tuple[float, float]]:
    """Steps/s of gymnasium's SyncVectorEnv and of the numpy vector env, random actions."""
    from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv

    native = {
        "CartPole-v1": CartPoleVectorEnv,
        "Acrobot-v1": AcrobotVectorEnv,
        "MountainCar-v0": MountainCarVectorEnv,
    }

    def run(venv: gym.vector.VectorEnv, actions: np.ndarray) -> None:
        venv.reset(seed=0)
        for a in actions:
            venv.step(a)

    out = {}
    for env_id, cls in native.items():
        sync = gym.vector.SyncVectorEnv([partial(gym.make, env_id)] * n)
        ours = cls(num_envs=n)
        actions = np.random.default_rng(0).integers(0, sync.single_action_space.n, (steps, n))
        out[env_id] = (
            n * steps / best_time(partial(run, sync, actions)),
            n * steps / best_time(partial(run, ours, actions)),
        )
    return out


MEMORY_SCRIPT = """
import json, numpy as np
import rein2_tiers
from rein2_tiers.config.schema import EnvConfig
from rein2_tiers.evaluation import EvalJob
from rein2_tiers.evaluation.vector import VectorBackend
from rein2_tiers.learners.forward import MLPSpec

def status(key):
    line = next(l for l in open("/proc/self/status") if l.startswith(key))
    return int(line.split()[1]) / 1024

spec = MLPSpec(((2, 256), (256, 256), (256, 3)), "relu", "argmax")
rng = np.random.default_rng(0)
weights = [rng.uniform(-0.06, 0.06, spec.n_weights).astype(np.float32) for _ in range(64)]
jobs = [EvalJob(EnvConfig(id="MountainCar-v0"), spec, w, tuple(range(p * 100, p * 100 + 100)))
        for p, w in enumerate(weights)]
before = status("VmRSS:")
VectorBackend().evaluate(jobs)
print(json.dumps({"after_imports_mib": before, "peak_mib": status("VmHWM:")}))
"""


def memory() -> dict[str, float]:
    """Peak resident memory of a fresh process that evaluates 64 [256, 256] agents x 100 episodes."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run(
        [sys.executable, "-c", MEMORY_SCRIPT], capture_output=True, text=True, check=True, env=env
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def e2e_config(name: str, n_envs: int, meta_steps: int) -> RunConfig:
    """The paper config for ``meta_steps``; with ``n_envs`` copies each rollout keeps its size."""
    from rein2_tiers.config import parse_config

    data = load_config(ROOT / "configs" / f"{name}.yaml").model_dump(mode="json")
    data["train"].update(
        meta_steps=meta_steps,
        checkpoint_every=meta_steps,
        log_formats=["csv"],
        progress_bar=False,
        n_envs=n_envs,
    )
    data["evaluation"]["final_episodes"] = 10
    kwargs = next(n for n in data["hierarchy"]["nodes"] if n["id"] == "meta")["learner"]["kwargs"]
    kwargs["n_steps"] //= n_envs
    return parse_config(data)


def end_to_end(
    backends: dict[str, Backend], names: Sequence[str], meta_steps: int = 64
) -> dict[str, dict[str, float]]:
    """Meta-steps/s of ``train()`` (rollouts, PPO updates, rechecks, checkpoint, final score)."""
    runs = {
        "serial": ("serial", 1),
        "vector": ("vector", 1),
        "population (n_envs=8)": ("vector", 8),
        "ray": ("ray", 1),
    }
    out: dict[str, dict[str, float]] = {}
    for name in names:
        out[name] = {}
        for label, (backend, n_envs) in runs.items():
            if backend not in backends:
                continue
            with tempfile.TemporaryDirectory() as run_dir:
                result = train(
                    e2e_config(name, n_envs, meta_steps), out_dir=run_dir, backend=backends[backend]
                )
                out[name][label] = meta_steps / result.wall_time
            print(f"  end to end {name} {label}", file=sys.stderr)
    return out


def ray_backend() -> Backend | None:
    try:
        from rein2_tiers.evaluation.ray import RayBackend
    except ImportError:
        return None
    return RayBackend(num_workers=2)


# -- report -------------------------------------------------------------------------------
COLUMNS = ("naive", "serial", "vector", "population", "ray")


def _k(rate: float | None) -> str:
    return "n/a" if rate is None else f"{rate / 1e3:,.0f}k" if rate < 1e7 else f"{rate / 1e6:,.1f}M"


def grid_table(cells: Sequence[Cell], have_ray: bool) -> str:
    head = "| env | net | N | P | " + " | ".join(COLUMNS) + " | bound | batched x naive | batched x bound |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for c in cells:
        rates = [
            _k(c.rates.get(col)) if col != "ray" or have_ray else "n/a (ray backend not available)"
            for col in COLUMNS
        ]
        if c.population == 1:
            rates[COLUMNS.index("population")] = "= vector"
        batched = c.steps / c.batch_s
        lines.append(
            f"| {c.env} | {list(c.net)} | {c.episodes} | {c.population} | "
            + " | ".join(rates)
            + f" | {_k(c.bound_rate)} | {batched / c.rates['naive']:.1f}x | {c.x_bound:.2f}x |"
        )
    return "\n".join(lines)


def targets(
    cells: Sequence[Cell], sync: dict[str, tuple[float, float]], mem: dict[str, float], total_s: float
) -> list[str]:
    """One line per target of the issue: met or missed, by how much."""
    lines = []
    vector = [c for c in cells if c.population == 1]
    pop = [c for c in cells if c.population > 1]
    worst = max(vector, key=lambda c: c.x_bound)
    lines.append(
        _verdict(
            f"vector <= 1.3x bound (worst: {worst.env} {list(worst.net)} N={worst.episodes}: "
            f"{worst.x_bound:.2f}x)",
            worst.x_bound <= 1.3,
        )
    )
    if pop:
        worst = max(pop, key=lambda c: c.x_bound)
        lines.append(
            _verdict(
                f"population <= 1.5x bound at P=64 (worst: {worst.env} {list(worst.net)} "
                f"N={worst.episodes}: {worst.x_bound:.2f}x)",
                worst.x_bound <= 1.5,
            )
        )
        big = [c for c in pop if c.net == (256, 256)]
        if big:
            low = min(big, key=lambda c: c.steps / c.batch_s / c.rates["naive"])
            x = low.steps / low.batch_s / low.rates["naive"]
            lines.append(
                _verdict(
                    f"population >= 50x naive, [256, 256] at P=64 (lowest: {low.env} "
                    f"N={low.episodes}: {x:.0f}x)",
                    x >= 50,
                )
            )
    for env_id in ("Acrobot-v1", "MountainCar-v0"):
        ratio = sync[env_id][1] / sync[env_id][0]
        lines.append(
            _verdict(
                f"{env_id} numpy vector env >= 10x SyncVectorEnv at 100 envs ({ratio:.1f}x)", ratio >= 10
            )
        )
    lines.append(
        _verdict(
            f"64 [256, 256] agents x 100 episodes < 1 GiB resident (peak {mem['peak_mib']:.0f} MiB)",
            mem["peak_mib"] < 1024,
        )
    )
    lines.append(_verdict(f"whole benchmark < 5 min ({total_s / 60:.1f} min)", total_s < 300))
    return lines


def _verdict(text: str, met: bool) -> str:
    return f"- {'met' if met else 'MISSED'}: {text}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="only [64, 64] nets and N = 10")
    parser.add_argument("--json", type=Path, help="also write every number to this file")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    nets, episodes = (NETS[:1], EPISODES[:1]) if args.quick else (NETS, EPISODES)
    backends: dict[str, Backend] = {"vector": VectorBackend(), "serial": SerialBackend()}
    ray = ray_backend()
    if ray is not None:
        backends["ray"] = ray
    try:
        cells = grid(nets, episodes, backends)
        sync = sync_vs_numpy()
        mem = memory()
        e2e = end_to_end(backends, ["cartpole_ppo_dqn", "mountaincar_ppo_dqn"])
    finally:
        if ray is not None:
            ray.close()
    total = time.perf_counter() - start
    print(report(cells, sync, mem, e2e, ray is not None, total))
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "cells": [{**vars(c), "bound_rate": c.bound_rate, "x_bound": c.x_bound} for c in cells],
                    "sync_vs_numpy": sync,
                    "memory": mem,
                    "end_to_end": e2e,
                    "total_s": total,
                },
                indent=2,
            )
        )
    return 0


def report(
    cells: Sequence[Cell],
    sync: dict[str, tuple[float, float]],
    mem: dict[str, float],
    e2e: dict[str, dict[str, float]],
    have_ray: bool,
    total: float,
) -> str:
    out = [
        "## Inner-env steps/s (untrained DQN, one core per process)",
        "",
        grid_table(cells, have_ray),
        "",
        "batched = vector at P = 1, population at P = 64. naive, serial: per env x net (they step one "
        "episode at a time). x bound = batched time / (env-only time + bare forward time).",
        "",
        "## Vector envs at 100 envs, random actions (steps/s)",
        "",
        "| env | gymnasium SyncVectorEnv | numpy vector env | ratio |",
        "|---|---|---|---|",
    ]
    out += [f"| {e} | {_k(s)} | {_k(v)} | {v / s:.1f}x |" for e, (s, v) in sync.items()]
    out += [
        "",
        f"## Memory: 64 [256, 256] agents x 100 episodes, MountainCar: peak {mem['peak_mib']:.0f} MiB "
        f"resident ({mem['after_imports_mib']:.0f} MiB after importing rein2_tiers)",
        "",
        "## End to end: meta-steps/s (train(), 64 meta-steps)",
        "",
    ]
    labels = list(dict.fromkeys(label for row in e2e.values() for label in row))
    out += ["| config | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    out += [
        f"| {name} | " + " | ".join(f"{row.get(label, float('nan')):.1f}" for label in labels) + " |"
        for name, row in e2e.items()
    ]
    out += ["", "## Targets", "", *targets(cells, sync, mem, total)]
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(main())
