"""Fold every JSON output below a results folder into one ``outputs.jsonl``: the part worth committing.

For the folders that a benchmark script or a ``kind: transfer`` study writes (one JSON per finished
unit, beside CSV curves and model zips that a rerun regenerates). Each line is
``{"file": <path below the folder>, "data": <the JSON>}``, sorted by path; lines of files no longer
on disk are kept, so folding twice loses nothing. Run directories and ``models/`` are skipped.

    python scripts/fold_results.py benchmarks/results/transfer_heldout [MORE ...]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

OUTPUTS = "outputs.jsonl"
SKIPPED = {"runs", "models"}


def fold(folder: Path) -> tuple[Path, int]:
    """Write ``<folder>/outputs.jsonl``; (its path, how many lines)."""
    path = folder / OUTPUTS
    lines: dict[str, object] = {}
    if path.is_file():
        for line in path.read_text().splitlines():
            entry = json.loads(line)
            lines[entry["file"]] = entry["data"]
    for file in sorted(folder.rglob("*.json")):
        rel = file.relative_to(folder)
        if SKIPPED & set(rel.parts[:-1]):
            continue
        lines[rel.as_posix()] = json.loads(file.read_text())
    text = "".join(json.dumps({"file": k, "data": lines[k]}, sort_keys=False) + "\n" for k in sorted(lines))
    path.write_text(text)
    return path, len(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", type=Path, nargs="+")
    args = parser.parse_args(argv)
    for folder in args.folders:
        if not folder.is_dir():
            print(f"fold_results: error: {folder} is not a folder", file=sys.stderr)
            return 2
    for folder in args.folders:
        path, n = fold(folder)
        print(f"wrote {path} ({n} outputs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
