"""The lint ratchet runs with the tests, so CI and a developer see the same verdict."""

from __future__ import annotations

import shutil
import subprocess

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
