"""No code reaches another file through ``sys.path`` edits or ``runpy``: every capability is an import.

A study names a registered function, a benchmark script calls the package, a test imports what it
tests; so everything runs from an installed wheel, and no study file can name code to execute.
"""

from __future__ import annotations

import re

import pytest
from conftest import ROOT

FORBIDDEN = re.compile(r"sys\.path\.(insert|append)|\brunpy\b")
FOLDERS = ("rein2_tiers", "benchmarks", "tests", "examples", "scripts")


def _sources() -> list[str]:
    files = [p for folder in FOLDERS for p in sorted((ROOT / folder).rglob("*.py"))]
    return [str(p.relative_to(ROOT)) for p in files if "results" not in p.relative_to(ROOT).parts]


@pytest.mark.parametrize("folder", FOLDERS)
def test_no_sys_path_edit_and_no_runpy(folder: str) -> None:
    offenders = [
        f"{path}:{n}: {line.strip()}"
        for path in _sources()
        if path.startswith(f"{folder}/") and path != "tests/test_no_path_tricks.py"
        for n, line in enumerate((ROOT / path).read_text().splitlines(), 1)
        if FORBIDDEN.search(line)
    ]
    assert not offenders, "\n".join(offenders)


def test_the_checker_sees_what_it_forbids(tmp_path) -> None:
    """The pattern catches each form (so the test above can fail)."""
    for line in ("sys.path.insert(0, here)", "sys.path.append(x)", "import runpy", "runpy.run_path(p)"):
        assert FORBIDDEN.search(line), line
    assert not FORBIDDEN.search("sys.paths = []  # runpyx")
