"""The lint ratchet runs with the tests, so CI and a developer see the same verdict."""

from __future__ import annotations

import shutil
import subprocess

import pytest
from conftest import ROOT

PATHS = ["rein2_tiers", "tests", "benchmarks", "examples", "scripts"]


@pytest.mark.skipif(shutil.which("ruff") is None, reason="ruff is in the [test] extra")
@pytest.mark.parametrize(
    "command", [["ruff", "check"], ["ruff", "format", "--check"]], ids=["check", "format"]
)
def test_ruff(command: list[str]) -> None:
    out = subprocess.run([*command, *PATHS], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
