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
factory's rollouts: :mod:`rein2_tiers.bench.factory`). numpy, torch and Ray workers run
single-threaded (figures per core).

Parts: :mod:`.eval_bound` (settings, agents, timing, the bound), :mod:`.eval_grid` (the grid, vector
envs, memory, end to end), :mod:`.eval_report` (the tables and targets). ``benchmarks/eval_throughput.py``
is the command.
"""

from __future__ import annotations

import time
from typing import Any

import torch

from rein2_tiers.bench.eval_bound import EPISODES, NETS
from rein2_tiers.bench.eval_grid import end_to_end, grid, memory, ray_backend, sync_vs_numpy
from rein2_tiers.bench.eval_report import report
from rein2_tiers.evaluation import Backend
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.evaluation.vector import VectorBackend


def measure(quick: bool = False) -> tuple[str, dict[str, Any]]:
    """Every measurement (``quick``: [64, 64] nets and N = 10 only): the report and its numbers."""
    torch.set_num_threads(1)
    start = time.perf_counter()
    nets, episodes = (NETS[:1], EPISODES[:1]) if quick else (NETS, EPISODES)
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
    numbers = {
        "cells": [{**vars(c), "bound_rate": c.bound_rate, "x_bound": c.x_bound} for c in cells],
        "sync_vs_numpy": sync,
        "memory": mem,
        "end_to_end": e2e,
        "total_s": total,
    }
    return report(cells, sync, mem, e2e, ray is not None, total), numbers
