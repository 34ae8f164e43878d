"""Every shell command README.md and docs/ show runs as written (or as the tiny form marked beside it).

The marker scheme is in ``tests/doc_commands.py``: an unmarked block runs as it is, a
``<!-- test: COMMAND -->`` block runs COMMAND instead, a ``<!-- test: skip (why) -->`` block is not run
and must say why. Each distinct command runs once, in its own folder with the checkout's ``configs/``,
``examples/`` and ``benchmarks/`` (its results left out, so nothing here writes into the checkout).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT
from doc_commands import Block, blocks, dangling_markers

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
ALL = [block for page in PAGES for block in blocks(page)]
RUN: dict[str, list[Block]] = {}
for _block in ALL:
    if _block.skip_reason is None:
        RUN.setdefault(_block.command, []).append(_block)


def _where(found: list[Block]) -> str:
    return ", ".join(f"{b.path.relative_to(ROOT)}:{b.line}" for b in found)


def _workspace(tmp: Path) -> Path:
    tmp.mkdir(parents=True, exist_ok=True)
    for name in ("configs", "examples"):
        (tmp / name).symlink_to(ROOT / name, target_is_directory=True)
    shutil.copytree(
        ROOT / "benchmarks", tmp / "benchmarks", ignore=shutil.ignore_patterns("results", "__pycache__")
    )
    return tmp


def run_command(command: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """Run ``command`` with ``bash -e -o pipefail`` in ``cwd``, this interpreter's bin first on PATH."""
    bin_dir = str(Path(sys.executable).parent)
    env = {**os.environ, "PATH": bin_dir + os.pathsep + os.environ.get("PATH", ""), "OMP_NUM_THREADS": "1"}
    return subprocess.run(
        ["bash", "-e", "-o", "pipefail", "-c", command],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def test_every_shell_block_is_found_and_every_marker_tests_a_block() -> None:
    assert len(ALL) >= 20 and RUN  # README's and the guide's blocks at least; some of them run
    assert any(b.path.name == "README.md" and b.skip_reason is None for b in ALL)
    dangling = {str(p.relative_to(ROOT)): dangling_markers(p) for p in PAGES if dangling_markers(p)}
    assert not dangling, f"markers with no shell block right after them: {dangling}"


def test_every_skip_says_why() -> None:
    for block in ALL:
        if block.marker is not None and block.marker.startswith("skip"):
            assert block.skip_reason, f"{_where([block])}: write the reason, <!-- test: skip (why) -->"


def test_an_unmarked_failing_block_fails(tmp_path: Path) -> None:
    """The scheme catches what slips by: an unmarked block that fails is run and fails; a skip is skipped."""
    page = tmp_path / "page.md"
    unmarked = "```bash\nrein2 validate configs/no_such.yaml\n```\n"
    page.write_text(unmarked + "\n<!-- test: skip (a server) -->\n```sh\nfalse\n```\n")
    found = blocks(page)
    assert [b.skip_reason for b in found] == [None, "a server"]
    assert run_command(found[0].command, _workspace(tmp_path / "ws"), timeout=120).returncode != 0


@pytest.mark.slow
@pytest.mark.parametrize("command", sorted(RUN), ids=[_where(RUN[c]) for c in sorted(RUN)])
def test_the_documented_command_runs(command: str, tmp_path: Path) -> None:
    out = run_command(command, _workspace(tmp_path))
    assert out.returncode == 0, (
        f"{_where(RUN[command])}\n$ {command}\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}"
    )
    # ... and does what the page says: a picture asked for with -o exists, a run trained with --out finished
    for picture in re.findall(r"-o (\S+)", command):
        assert (tmp_path / picture).stat().st_size > 0, f"{command}: no {picture}"
    for out_dir in re.findall(r"rein2 train \S+ [^&]*?--out (\S+)", command):
        assert list((tmp_path / out_dir).glob("*/result.json")), f"{command}: no finished run in {out_dir}"
