"""The fair race: inner-env steps until a first CONFIRMED solver, by one harness for every algorithm.

REIN-2's cost is inner-environment steps (every meta-step is N whole episodes), so its baselines are
raced on the same axis. For each env x algo x seed the algorithm trains; every ``--every`` env steps
its current greedy policy plays 10 fresh episodes; when that mean reaches the env's solve threshold
(CartPole-v1 475, Acrobot-v1 -100, MountainCar-v0 -110) the same policy plays 100 more fresh episodes,
and the run stops at the first policy whose 100-episode mean passes too (or at ``--budget``).

    python benchmarks/race.py --env CartPole-v1 --algos ppo a2c dqn ars cmaes --seeds 10 11 12 \\
        --budget 200000 --every 2500 --out benchmarks/results/race/

Algorithms: SB3 PPO, A2C, DQN and sb3-contrib ARS with RL Zoo hyperparameters (``race_zoo.ZOO``), and
CMA-ES (the ``cma`` package) over the very network REIN-2 writes: an SB3 DQN ``MlpPolicy`` Q-net
[64, 64] (its ``q_net`` weights only, 4 610 on CartPole), all weights searched from SB3's
initialisation, each candidate scored greedily (argmax) on N = 10 episodes, every one of those
episodes counted as cost; ``cmaes_linear``: the same over the linear Q-net (``net_arch: []``) that the
``*_linear_best`` configs write. Needs the ``[bench]`` extra (``pip install -e '.[bench]'``).

Accounting, the same for all: the env steps are the algorithm's own (SB3 ``num_timesteps``; for
CMA-ES every step of every candidate episode; for REIN-2 every inner step its run plays, screening
and re-checks alike, counted under its evaluation backend). The referee's 10-episode checkpoint
evaluations and 100-episode confirmations are charged to no one but counted apart for every
algorithm (``referee_check_steps``, ``referee_confirm_steps``; ``all_in_env_steps`` adds them to
the own steps of a confirmed solver). A checkpoint every 2 500 steps rounds a fast learner up to a
multiple of 2 500: ``--every 500`` is finer than one ARS update near a CartPole solver (4 episodes).
Episode seeds: the training envs use the run seed (SB3 ``make_vec_env(seed=...)``); CMA-ES fitness
episodes, checkpoint episodes and confirmation episodes are drawn from three disjoint seed ranges,
fresh at every use.

Output per (env, algo, seed) under ``--out/<env>/``: ``<algo>_seed<seed>.json`` (steps to the first
confirmed solver or null, steps to the first 10-episode hit, every confirmation tried, wall seconds,
the hyperparameters) and ``<algo>_seed<seed>.csv`` (columns env_steps, score: the 10-episode curve,
usable as a ``--baseline`` curve). ``--out/report.md`` is rebuilt from all JSON files on every run.
A finished (env, algo, seed) is skipped on rerun unless it was cut short by a smaller budget.

The harness is split by part, each importable as ``race.<name>`` too: ``race_referee.py`` (thresholds,
episode seeds, the greedy episode runner, the referee), ``race_zoo.py`` (the RL Zoo settings, the SB3
and CMA-ES contestants), ``race_rein2.py`` (the REIN-2 contestant and its step-counting backend),
``race_report.py`` (``report.md``). This file runs the races and writes the per-run files.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # CPU is shared: one thread per process

import argparse
import csv
import json
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import torch

torch.set_num_threads(1)

# The harness lives in sibling modules; this folder is on sys.path however the script is loaded
# (``python benchmarks/race.py``, a test's importlib, a study's runpy).
_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

from race_referee import (
    CONFIRM_EPISODES,
    CONFIRM_SEEDS,
    EVAL_EPISODES,
    EVAL_SEEDS,
    FITNESS_SEEDS,
    THRESHOLD,
    Episodes,
    NumpyQNet,
    Referee,
    RefereeCallback,
    Solved,
)
from race_rein2 import (
    CONFIGS,
    ENV_STEM,
    EXTRA_REIN2,
    REIN2,
    CountingBackend,
    Rein2Referee,
    rein2_config,
    rein2_run,
)
from race_report import (
    ALGOS,
    _median,
    _referee,
    _steps,
    write_report,
)
from race_zoo import (
    ARS_TUNED,
    BASELINES,
    CMAES,
    CMAES_LINEAR,
    NORM,
    ZOO,
    cmaes_run,
    sb3_run,
)

# Every name above stays importable as ``race.<name>``: sibling scripts and tests use them.
__all__ = [
    "ALGOS",
    "ARS_TUNED",
    "BASELINES",
    "CMAES",
    "CMAES_LINEAR",
    "CONFIGS",
    "CONFIRM_EPISODES",
    "CONFIRM_SEEDS",
    "ENV_STEM",
    "EVAL_EPISODES",
    "EVAL_SEEDS",
    "EXTRA_REIN2",
    "FITNESS_SEEDS",
    "NORM",
    "REIN2",
    "THRESHOLD",
    "ZOO",
    "CountingBackend",
    "Episodes",
    "NumpyQNet",
    "Referee",
    "RefereeCallback",
    "Rein2Referee",
    "Solved",
    "_median",
    "_referee",
    "_steps",
    "cmaes_run",
    "finished",
    "main",
    "race_one",
    "rein2_config",
    "rein2_run",
    "sb3_run",
    "stem",
    "write_report",
]

EXTRA_REIN2.clear()  # each load of this script starts with no --rein2-config names, as before the split


def stem(out: Path, env_id: str, algo: str, seed: int) -> Path:
    return out / env_id / f"{algo}_seed{seed}"


def finished(path: Path, budget: int) -> bool:
    if not path.with_suffix(".json").exists():
        return False
    result = json.loads(path.with_suffix(".json").read_text())
    return result["confirmed_env_steps"] is not None or result["budget"] >= budget


def race_one(
    env_id: str,
    algo: str,
    seed: int,
    budget: int,
    every: int,
    out: str,
    verbose: bool = False,
    rein2_configs: dict[str, Path] | None = None,
) -> dict[str, Any]:
    torch.set_num_threads(1)
    EXTRA_REIN2.update(rein2_configs or {})  # a worker process starts without the parent's
    path = stem(Path(out), env_id, algo, seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    referee = Referee(env_id, seed, every, log=f"{env_id} {algo} seed {seed}:" if verbose else "")
    start = time.perf_counter()
    if algo in ("cmaes", "cmaes_linear"):
        used, hp = cmaes_run(env_id, seed, budget, referee, CMAES if algo == "cmaes" else CMAES_LINEAR)
    elif algo in REIN2 or algo in EXTRA_REIN2:
        used, hp = rein2_run(algo, env_id, seed, budget, referee)
    else:
        used, hp = sb3_run(algo, env_id, seed, budget, referee)
    result = {
        "env": env_id,
        "algo": algo,
        "seed": seed,
        "threshold": referee.threshold,
        "budget": budget,
        "every": every,
        "confirmed_env_steps": referee.confirmed,
        "first_hit_env_steps": referee.first_hit,
        "env_steps_used": used,
        "confirmations": referee.confirmations,
        "referee_check_steps": referee.checkpoint_steps,
        "referee_confirm_steps": referee.confirmation_steps,
        "all_in_env_steps": None
        if referee.confirmed is None
        else referee.confirmed + referee.checkpoint_steps + referee.confirmation_steps,
        "final_score_10": referee.curve[-1][1] if referee.curve else None,
        "wall_seconds": round(time.perf_counter() - start, 1),
        "hyperparameters": hp,
        **referee.extra,
    }
    with open(path.with_suffix(".csv"), "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["env_steps", "score"])
        writer.writerows((s, round(m, 3)) for s, m in referee.curve)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(path.with_suffix(".json"))  # the JSON is the "finished" marker: written last
    return result


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", nargs="+", default=["CartPole-v1"], choices=sorted(THRESHOLD))
    parser.add_argument("--algos", nargs="+", default=None, help=f"of {', '.join(ALGOS)} (default: all)")
    parser.add_argument(
        "--rein2-config",
        nargs="+",
        default=[],
        metavar="NAME=PATH",
        help="race this REIN-2 YAML (a linear inner Q-net) as algo NAME; NAME joins --algos",
    )
    parser.add_argument("--seeds", nargs="+", type=int, default=[10, 11, 12])
    parser.add_argument("--budget", type=int, default=200_000, help="env steps per run")
    parser.add_argument("--every", type=int, default=2500, help="env steps between checkpoints")
    parser.add_argument("--out", default="benchmarks/results/race/")
    parser.add_argument("--verbose", action="store_true", help="every checkpoint's score on stderr")
    parser.add_argument("--workers", type=int, default=1, help="processes at once (at most 2)")
    args = parser.parse_args(argv)
    for item in args.rein2_config:
        name, sep, where = item.partition("=")
        if not sep or not name or not Path(where).is_file():
            parser.error(f"--rein2-config {item!r}: want NAME=PATH of an existing YAML file")
        EXTRA_REIN2[name] = Path(where).resolve()
    if args.algos is None:
        args.algos = [*ALGOS, *EXTRA_REIN2] if not EXTRA_REIN2 else list(EXTRA_REIN2)
    unknown = [a for a in args.algos if a not in ALGOS and a not in EXTRA_REIN2]
    if unknown:
        parser.error(f"--algos: unknown {unknown}; choose from {ALGOS} or a --rein2-config NAME")
    out = Path(args.out)
    jobs = [
        (env_id, algo, seed)
        for env_id in args.env
        for algo in args.algos
        for seed in args.seeds
        if not finished(stem(out, env_id, algo, seed), args.budget)
    ]
    skipped = len(args.env) * len(args.algos) * len(args.seeds) - len(jobs)
    print(f"race: {len(jobs)} runs to do, {skipped} finished ones skipped", flush=True)

    def show(r: dict[str, Any]) -> None:
        print(
            f"{r['env']} {r['algo']} seed {r['seed']}: confirmed {r['confirmed_env_steps']}, "
            f"first 10-ep hit {r['first_hit_env_steps']}, {r['env_steps_used']} steps, {r['wall_seconds']} s",
            flush=True,
        )

    workers = max(1, min(args.workers, 2))
    if workers == 1:
        for job in jobs:
            show(race_one(*job, args.budget, args.every, str(out), args.verbose, EXTRA_REIN2))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            b, e, v = args.budget, args.every, args.verbose
            futures = [pool.submit(race_one, *job, b, e, str(out), v, EXTRA_REIN2) for job in jobs]
            for future in futures:
                show(future.result())
    if out.exists():
        print(f"report: {write_report(out)}")


if __name__ == "__main__":
    main()
