"""The lint ratchet runs with the tests, so CI and a developer see the same verdict."""

from __future__ import annotations

import ast
import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT

PATHS = ["rein2_tiers", "tests", "benchmarks", "examples", "scripts"]
# ruff formats the ```python blocks of Markdown too (it lints none): the docs' examples stay formatted.
DOCS = ["docs", "README.md"]


@pytest.mark.skipif(shutil.which("ruff") is None, reason="ruff is in the [test] extra")
@pytest.mark.parametrize(
    "command",
    [["ruff", "check", *PATHS], ["ruff", "format", "--check", *PATHS, *DOCS]],
    ids=["check", "format"],
)
def test_ruff(command: list[str]) -> None:
    out = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def _csv_writers_without_lf(path: Path) -> list[str]:
    """The ``csv.writer`` / ``csv.DictWriter`` calls of ``path`` without ``lineterminator="\\n"``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)):
            continue
        func = node.func
        if not (
            isinstance(func.value, ast.Name)
            and func.value.id == "csv"
            and func.attr in ("writer", "DictWriter")
        ):
            continue
        ends = [k.value for k in node.keywords if k.arg == "lineterminator"]
        if not (ends and isinstance(ends[0], ast.Constant) and ends[0].value == "\n"):
            found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    return found


def test_every_csv_the_project_writes_ends_its_lines_with_lf() -> None:
    """The csv module's default line ending is ``\\r\\n``; a run's files use ``\\n``, as SB3's CSV does."""
    files = [p for folder in PATHS for p in sorted((ROOT / folder).rglob("*.py")) if "results" not in p.parts]
    writers = [w for p in files for w in _csv_writers_without_lf(p)]
    assert not writers, f"csv writers without lineterminator='\\n': {writers}"
