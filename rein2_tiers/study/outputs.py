"""``outputs.jsonl``: a script's (or transfer study's) JSON outputs folded into one committed file.

A benchmark script or a ``kind: transfer`` study writes one JSON per finished unit, beside CSV
curves and model zips that a rerun regenerates. Only the JSONs are worth keeping, and as one file:
each line is ``{"file": <path below the folder>, "data": <the JSON>}``, sorted by path. Folding keeps
the lines of files no longer on disk, so folding twice loses nothing; ``unfold`` writes the files
back (for a script that reads the folder). Run directories and ``models/`` are not folded.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

OUTPUTS = "outputs.jsonl"
SKIPPED = {"runs", "models"}


def read_outputs(folder: Path) -> dict[str, Any]:
    """Path below ``folder`` -> its JSON, from ``<folder>/outputs.jsonl`` ({} without one)."""
    path = folder / OUTPUTS
    if not path.is_file():
        return {}
    lines = (json.loads(line) for line in path.read_text().splitlines() if line)
    return {entry["file"]: entry["data"] for entry in lines}


def fold(folder: Path) -> tuple[Path, int]:
    """Write ``<folder>/outputs.jsonl`` from the JSONs below it and its lines kept from before."""
    lines = read_outputs(folder)
    for file in sorted(folder.rglob("*.json")):
        rel = file.relative_to(folder)
        if not SKIPPED & set(rel.parts[:-1]):
            lines[rel.as_posix()] = json.loads(file.read_text())
    path = folder / OUTPUTS
    path.write_text("".join(json.dumps({"file": k, "data": lines[k]}) + "\n" for k in sorted(lines)))
    return path, len(lines)


def unfold(folder: Path, dest: Path) -> int:
    """Write each folded output of ``folder`` to ``dest/<its path>`` (with the markdown beside); how many."""
    outputs = read_outputs(folder)
    for rel in outputs:  # every path checked before anything is written
        if Path(rel).is_absolute() or ".." in Path(rel).parts:
            raise ValueError(f"{folder / OUTPUTS}: {rel!r} is not a path below the folder")
    for rel, data in outputs.items():
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(data, indent=1) + "\n")
    for md in folder.rglob("*.md"):
        target = dest / md.relative_to(folder)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(md.read_text())
    return len(outputs)


def restore_missing(folder: Path, dest: Path) -> int:
    """Write each folded output of ``folder`` that ``dest`` lacks (never overwriting one); how many.

    A transfer study's committed outputs live folded in its record; its functions read and skip
    files, so the results folder gets the missing ones first and the committed trials read finished.
    """
    outputs = read_outputs(folder)
    written = 0
    for rel, data in outputs.items():
        if Path(rel).is_absolute() or ".." in Path(rel).parts:
            raise ValueError(f"{folder / OUTPUTS}: {rel!r} is not a path below the folder")
        target = dest / rel
        if target.exists():
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(data, indent=1) + "\n")
        written += 1
    return written
