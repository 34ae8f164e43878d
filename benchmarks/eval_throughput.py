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

Parts: ``eval_throughput_bound.py`` (settings, agents, timing, the bound), ``eval_throughput_grid.py``
(the grid, vector envs, memory, end to end), ``eval_throughput_report.py`` (the tables and targets).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import json
import time
from collections.abc import Sequence

import torch

from rein2_tiers.evaluation import Backend
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.evaluation.vector import VectorBackend

torch.set_num_threads(1)

# The measurements and the report live in sibling modules; this folder is on sys.path however the
# script is loaded.
_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

from eval_throughput_bound import EPISODES, NETS
from eval_throughput_grid import end_to_end, grid, memory, ray_backend, sync_vs_numpy
from eval_throughput_report import report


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


if __name__ == "__main__":
    sys.exit(main())
