"""The type check runs with the tests, so CI and a developer see the same verdict.

Configuration is ``[tool.mypy]`` in pyproject.toml: its ``files`` are the package and the benchmark
scripts (``benchmarks/*.py``, which import their siblings by bare name, e.g. ``from race_referee
import ...``; mypy resolves those because it puts the folder of a script outside any package on its
search path), so a bare ``mypy`` checks what this test checks. A cold run takes about a minute and a
half of CPU (mypy reads torch, numpy and gymnasium); later runs reuse ``.mypy_cache`` and take
seconds. The run starts in the background when the suite is collected (``conftest.early_run``): on
two cores it overlaps the other tests instead of adding its minute to the suite.
"""

from __future__ import annotations

import importlib.util
import sys

import pytest
from conftest import early_run

MYPY = [sys.executable, "-m", "mypy"]  # the files are pyproject's [tool.mypy] files


@pytest.mark.slow
@pytest.mark.early(MYPY)
@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is in the [test] extra")
def test_mypy() -> None:
    code, out = early_run(MYPY)
    assert code == 0, out
