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
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
ROOT = Path(__file__).resolve().parents[1]

import argparse
import json
import shutil
import tempfile
import time
from typing import Any

import yaml

from rein2_tiers.study.overrides import apply_override


def measure(
    config: str,
    meta_steps: int,
    n_envs: int,
    seed: int,
    keep: Path | None,
    overrides: dict[str, Any] | None = None,
    as_study: bool = False,
) -> dict[str, Any]:
    """Train ``config`` for ``meta_steps`` with ``train.n_envs = n_envs``; its timings and counts.

    ``overrides``: dotted paths as in a study file; ``as_study``: CSV logs only, no progress bar.
    """
    import torch

    from rein2_tiers.config import load_config
    from rein2_tiers.config.load import parse_config
    from rein2_tiers.run import train

    torch.set_num_threads(1)
    data = load_config(config).model_dump()
    data["seed"] = seed
    data["train"]["meta_steps"] = meta_steps
    data["train"]["n_envs"] = n_envs
    data["train"]["log_formats"] = [f for f in data["train"]["log_formats"] if f != "stdout"]
    if as_study:
        data["train"].update(progress_bar=False, log_formats=["csv"])
    for dotted, value in (overrides or {}).items():
        apply_override(data, dotted, value)
    cfg = parse_config(data)
    out = Path(tempfile.mkdtemp(prefix="rein2_throughput_")) if keep is None else keep
    try:
        wall, cpu = time.perf_counter(), time.process_time()
        result = train(cfg, out_dir=out)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    finally:
        if keep is None:
            shutil.rmtree(out, ignore_errors=True)
    return {
        "config": config,
        "overrides": overrides or {},
        "as_study": as_study,
        "n_envs": n_envs,
        "seed": seed,
        "meta_steps": result.meta_steps,
        "inner_steps": result.inner_steps,
        "wall_s": wall,
        "cpu_s": cpu,
        "meta_per_s_wall": result.meta_steps / wall,
        "meta_per_s_cpu": result.meta_steps / cpu,
        "inner_per_s_cpu": result.inner_steps / cpu,
    }


def row(m: dict[str, Any], extrapolate: int) -> str:
    text = (
        f"{Path(m['config']).stem} n_envs={m['n_envs']} {m['overrides'] or ''} seed={m['seed']}: "
        f"{m['meta_steps']} meta-steps, "
        f"{m['inner_steps'] / 1e6:.2f} M inner steps in {m['wall_s']:.1f} s wall / {m['cpu_s']:.1f} s CPU = "
        f"{m['meta_per_s_wall']:.1f} / {m['meta_per_s_cpu']:.1f} meta-steps/s, "
        f"{m['inner_per_s_cpu'] / 1e3:.0f} k inner steps/s (CPU)"
    )
    if extrapolate:
        text += (
            f"; {extrapolate} meta-steps: {extrapolate / m['meta_per_s_wall'] / 60:.1f} min wall, "
            f"{extrapolate / m['meta_per_s_cpu'] / 60:.1f} min CPU"
        )
    return text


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
