"""End-to-end training throughput: meta-steps/s and inner steps/s of `rein2 train`, per config x n_envs.

    python benchmarks/meta_throughput.py configs/mountaincar_ppo_dqn.yaml --meta-steps 2000
    python benchmarks/meta_throughput.py configs/mountaincar_ppo_dqn_best.yaml --n-envs 1 4 8 16
    python benchmarks/meta_throughput.py CONFIG --keep /tmp/runs    # keep the run dirs (CSV diffs)
    python benchmarks/meta_throughput.py CONFIG --n-envs 8 --set nodes.meta.learner.kwargs.n_steps=1
    python benchmarks/meta_throughput.py CONFIG --as-study          # CSV logs only, like a study trial

Each run trains in a fresh temporary run directory (deleted afterwards unless ``--keep``), in
this process, single-threaded like a study worker (OMP/MKL/torch threads = 1). Reported:
wall time, the process's CPU time (robust to other load on the machine), and the rates over
each. ``--extrapolate`` adds the wall/CPU time of that many meta-steps at the measured rate
(an upper bound for runs whose agents learn to end episodes early).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # set before numpy loads: single-threaded like a study worker

import argparse
import json
from pathlib import Path

import yaml

from rein2_tiers.bench.meta import measure, row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("configs", nargs="+")
    parser.add_argument("--meta-steps", type=int, default=2000)
    parser.add_argument("--n-envs", type=int, nargs="+", default=[1])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--extrapolate", type=int, default=150_000, help="meta-steps to extrapolate to (0: none)"
    )
    parser.add_argument("--keep", type=Path, help="parent folder for the run dirs, kept")
    parser.add_argument("--json", type=Path, help="append the measurements to this JSON-lines file")
    parser.add_argument(
        "--set", action="append", default=[], metavar="PATH=YAML", help="a study-style override"
    )
    parser.add_argument(
        "--as-study", action="store_true", help="CSV logs only, no progress bar (a study trial)"
    )
    args = parser.parse_args(argv)
    overrides = {k: yaml.safe_load(v) for k, v in (item.split("=", 1) for item in args.set)}
    for config in args.configs:
        for n_envs in args.n_envs:
            m = measure(config, args.meta_steps, n_envs, args.seed, args.keep, overrides, args.as_study)
            print(row(m, args.extrapolate), flush=True)
            if args.json:
                with args.json.open("a") as f:
                    f.write(json.dumps(m) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
