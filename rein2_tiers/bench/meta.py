"""End-to-end training throughput: meta-steps/s and inner steps/s of ``rein2 train``, per config x n_envs.

    python benchmarks/meta_throughput.py configs/mountaincar_ppo_dqn.yaml --meta-steps 2000
    python benchmarks/meta_throughput.py configs/mountaincar_ppo_dqn_best.yaml --n-envs 1 4 8 16
    python benchmarks/meta_throughput.py CONFIG --keep /tmp/runs    # keep the run dirs (CSV diffs)
    python benchmarks/meta_throughput.py CONFIG --n-envs 8 --set nodes.meta.learner.kwargs.n_steps=1
    python benchmarks/meta_throughput.py CONFIG --as-study          # CSV logs only, like a study trial

``benchmarks/meta_throughput.py`` is the command. Each run trains in a fresh temporary run
directory (deleted afterwards unless ``--keep``), in this process, single-threaded like a study
worker (OMP/MKL/torch threads = 1). Reported: wall time, the process's CPU time (robust to other
load on the machine), and the rates over each. ``--extrapolate`` adds the wall/CPU time of that
many meta-steps at the measured rate (an upper bound for runs whose agents learn to end episodes early).
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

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
