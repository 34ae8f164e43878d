"""Evaluation throughput of generated agents: every backend against naive SB3 and the bound.

    python benchmarks/eval_throughput.py            # full grid, < 5 min on 2 cores
    python benchmarks/eval_throughput.py --quick    # [64, 64], N = 10 only
    python benchmarks/eval_throughput.py --json out.json

What is measured: :mod:`rein2_tiers.bench.eval_throughput`.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # set before numpy loads: figures per core

import argparse
import json
from pathlib import Path

from rein2_tiers.bench.eval_throughput import measure


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="only [64, 64] nets and N = 10")
    parser.add_argument("--json", type=Path, help="also write every number to this file")
    args = parser.parse_args(argv)
    text, numbers = measure(args.quick)
    print(text)
    if args.json:
        args.json.write_text(json.dumps(numbers, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
