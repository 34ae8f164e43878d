"""The measurements of :mod:`rein2_tiers.bench.eval_throughput`: the grid of backends against the bound, the
vector envs against gymnasium's, peak memory, and end-to-end meta-steps per second.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any, cast

import gymnasium as gym
import numpy as np

from rein2_tiers.bench.eval_bound import (
    ENVS,
    POPULATIONS,
    Cell,
    RecordingBatch,
    agents,
    bare_forward,
    best_time,
    capped_rate,
    env_replay,
    interleaved_best,
    jobs_for,
    naive_rate,
)
from rein2_tiers.config import load_config
from rein2_tiers.config.schema import EnvConfig, RunConfig
from rein2_tiers.evaluation import Backend, EvalJob
from rein2_tiers.evaluation.episodes import run_population
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.inner.batch import EpisodeBatch, make_episode_batch
from rein2_tiers.inner.vector_env import AcrobotVectorEnv, MountainCarVectorEnv
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.run import train

CONFIGS = Path("configs")
"""The bundled configs the end-to-end rows train (a checkout's, relative to the working directory)."""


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
    cell.steps = sum(r.steps for r in run_population(cast(EpisodeBatch, rec), jobs))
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
        assert isinstance(sync.single_action_space, gym.spaces.Discrete)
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
    out = subprocess.run([sys.executable, "-c", MEMORY_SCRIPT], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def e2e_config(name: str, n_envs: int, meta_steps: int) -> RunConfig:
    """The paper config for ``meta_steps``; with ``n_envs`` copies each rollout keeps its size."""
    from rein2_tiers.config import parse_config

    data = load_config(CONFIGS / f"{name}.yaml").model_dump(mode="json")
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
