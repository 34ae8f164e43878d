"""The type check runs with the tests, so CI and a developer see the same verdict.

Configuration is ``[tool.mypy]`` in pyproject.toml. A cold run takes about half a minute
(mypy reads torch, numpy and gymnasium); later runs reuse ``.mypy_cache`` and take seconds.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest
from conftest import ROOT


@pytest.mark.slow
@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is in the [test] extra")
def test_mypy() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "mypy", "rein2_tiers"], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stdout + out.stderr
