"""The shell blocks of README.md and docs/, each with its test marker (run by tests/test_doc_commands.py).

A fenced ``bash``, ``sh``, ``shell`` or ``console`` block runs as written, in a fresh folder that holds the
checkout's ``configs/``, ``examples/`` and ``benchmarks/`` (without its results). An HTML comment on the
line right before the block changes that:

- ``<!-- test: skip (why) -->``: the block is not run; the reason is required (a long study, an install,
  a server, a sequence stopped by hand).
- ``<!-- test: COMMAND -->``: COMMAND runs instead, a tiny form of the block (fewer meta-steps, a
  smaller budget) that must exit with 0.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

FENCE = re.compile(r"^```(bash|sh|shell|console)\s*$")
MARKER = re.compile(r"^<!--\s*test:\s*(.*?)\s*-->\s*$")
SKIP = re.compile(r"^skip\s*\((.+)\)$")


@dataclass(frozen=True)
class Block:
    """One shell block: where it is, what it says, and what the test does with it."""

    path: Path
    line: int  # 1-based line of the opening fence
    text: str  # the block's commands
    marker: str | None  # the marker's text, or None

    @property
    def skip_reason(self) -> str | None:
        match = SKIP.match(self.marker or "")
        return match.group(1).strip() if match else None

    @property
    def command(self) -> str:
        """What runs: the marker's command, or the block's lines (a console prompt ``$ `` dropped)."""
        if self.marker is not None and self.skip_reason is None:
            return self.marker
        lines = [line[2:] if line.startswith("$ ") else line for line in self.text.splitlines()]
        return "\n".join(lines)


def blocks(path: Path) -> list[Block]:
    """Every shell block of a Markdown file, with the marker right before it (blank lines between allowed)."""
    lines = path.read_text().splitlines()
    found = []
    i = 0
    while i < len(lines):
        if FENCE.match(lines[i]):
            j = i - 1
            while j >= 0 and not lines[j].strip():
                j -= 1
            match = MARKER.match(lines[j]) if j >= 0 else None
            end = next(k for k in range(i + 1, len(lines)) if lines[k].startswith("```"))
            text = "\n".join(lines[i + 1 : end])
            found.append(Block(path, i + 1, text, match.group(1) if match else None))
            i = end
        elif lines[i].startswith("```"):  # another fence: skip to its end
            i = next(k for k in range(i + 1, len(lines)) if lines[k].startswith("```"))
        i += 1
    return found


def dangling_markers(path: Path) -> list[int]:
    """Lines of markers that no shell block follows (a marker that tests nothing)."""
    lines = path.read_text().splitlines()
    bad = []
    for i, line in enumerate(lines):
        if MARKER.match(line):
            j = i + 1
            while j < len(lines) and not lines[j].strip():
                j += 1
            if j >= len(lines) or not FENCE.match(lines[j]):
                bad.append(i + 1)
    return bad
