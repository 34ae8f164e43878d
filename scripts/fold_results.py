"""Fold every JSON output below a results folder into its ``outputs.jsonl``, or write them back.

For the folders that a benchmark script or a ``kind: transfer`` study writes (rein2_tiers.study.outputs):

    python scripts/fold_results.py benchmarks/results/transfer_heldout [MORE ...]
    python scripts/fold_results.py --unfold /tmp/heldout benchmarks/results/transfer_heldout
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rein2_tiers.study.outputs import fold, unfold


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("folders", type=Path, nargs="+")
    parser.add_argument("--unfold", type=Path, default=None, metavar="DEST", help="write the files to DEST")
    args = parser.parse_args(argv)
    for folder in args.folders:
        if not folder.is_dir():
            print(f"fold_results: error: {folder} is not a folder", file=sys.stderr)
            return 2
    if args.unfold is not None and len(args.folders) != 1:
        print("fold_results: error: --unfold takes one folder", file=sys.stderr)
        return 2
    for folder in args.folders:
        if args.unfold is not None:
            print(f"wrote {unfold(folder, args.unfold)} outputs below {args.unfold}")
        else:
            path, n = fold(folder)
            print(f"wrote {path} ({n} outputs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
