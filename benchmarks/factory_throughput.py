"""Top-level meta-steps per second of the bundled factory: batched rollouts against the reference.

    python benchmarks/factory_throughput.py            # ~1.5 min on 2 cores
    python benchmarks/factory_throughput.py --quick    # ~30 s: fewer steps, no lockstep row
    python benchmarks/factory_throughput.py --json out.json

What is measured: :mod:`rein2_tiers.bench.factory`.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # set before numpy loads: single-threaded

import argparse
import json
from pathlib import Path

from rein2_tiers.bench.factory import measure


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps, no lockstep row")
    parser.add_argument("--json", type=Path, help="also write every number to this file")
    args = parser.parse_args(argv)
    text, numbers = measure(args.quick)
    print(text)
    if args.json:
        args.json.write_text(json.dumps(numbers, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
