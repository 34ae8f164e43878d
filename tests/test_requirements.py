"""Every third-party import is declared where the command that runs it installs it.

The ``ast`` of every module in ``rein2_tiers/``, ``tests/``, ``examples/``, ``scripts/`` and
``benchmarks/`` gives its top-level imports; ``importlib.metadata.packages_distributions()`` maps an
import name to the distribution that provides it; ``pyproject.toml`` says what each command installs:

- the test command (``pip install -e '.[test]'``) runs the tests and scripts and type-checks the
  package and the benchmarks (mypy imports what they import): all of them, within the main
  dependencies and ``[test]``;
- the main job (``pip install -e .``) runs the examples: the main dependencies only;
- an optional import of the package (Ray, Optuna) is also in the extra its install hint names, and
  a benchmark's in ``[bench]`` or ``[ray]``.
"""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from collections.abc import Iterator
from functools import cache
from importlib.metadata import packages_distributions
from pathlib import Path

from conftest import ROOT

FOLDERS = ("rein2_tiers", "tests", "examples", "scripts", "benchmarks")
LOCAL = {"rein2_tiers", "tests", "conftest"}


def _normal(name: str) -> str:
    """A distribution name as PEP 503 compares them (``PyYAML`` = ``pyyaml``,
    ``sb3_contrib`` = ``sb3-contrib``)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def _names(requirements: list[str]) -> set[str]:
    """The distribution names of PEP 508 requirement strings (``"torch>=2.3,<3"`` -> ``torch``)."""
    found = (re.match(r"[A-Za-z0-9][A-Za-z0-9._-]*", r.strip()) for r in requirements)
    return {_normal(m.group(0)) for m in found if m}


def _declared() -> tuple[set[str], dict[str, set[str]]]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = {name: _names(reqs) for name, reqs in project["optional-dependencies"].items()}
    return _names(project["dependencies"]), extras


def _third_party_imports(path: Path) -> Iterator[str]:
    """Top-level names ``path`` imports that are neither the standard library nor this repository's."""
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            top = name.split(".")[0]
            if top in sys.stdlib_module_names or top in LOCAL:
                continue
            sibling = path.parent / top  # a script folder's modules import their neighbours by bare name
            script_folder = not (path.parent / "__init__.py").is_file()
            if script_folder and (sibling.with_suffix(".py").is_file() or sibling.is_dir()):
                continue
            yield top


@cache
def _imports() -> dict[tuple[str, str], list[str]]:
    """(folder, import name) -> the files that import it."""
    found: dict[tuple[str, str], list[str]] = {}
    for folder in FOLDERS:
        for path in sorted((ROOT / folder).rglob("*.py")):
            if "results" in path.relative_to(ROOT).parts:  # study outputs, not code
                continue
            for top in set(_third_party_imports(path)):
                found.setdefault((folder, top), []).append(str(path.relative_to(ROOT)))
    return found


def test_every_import_is_declared_for_the_command_that_runs_it() -> None:
    main, extras = _declared()
    tested = main | extras["test"]
    provider = packages_distributions()
    problems = []
    for (folder, top), files in sorted(_imports().items()):
        where = f"{top} (imported by {files[0]}{' and others' if len(files) > 1 else ''})"
        dists = {_normal(d) for d in provider.get(top, [])}
        if not dists:
            problems.append(f"{where}: no installed distribution provides it (declare it, then reinstall)")
            continue
        if not dists & tested:
            problems.append(f"{where}: {'/'.join(sorted(dists))} is in neither dependencies nor [test]")
        if folder == "examples" and not dists & main:
            problems.append(f"{where}: an example needs only the main dependencies")
        if folder == "rein2_tiers" and not dists & main:
            users = set().union(*(reqs for name, reqs in extras.items() if name != "test"))
            if not dists & users:
                problems.append(f"{where}: an optional import must be in a user extra ([ray], [bench] ...)")
        if folder == "benchmarks" and not dists & (main | extras["bench"] | extras["ray"]):
            problems.append(f"{where}: a benchmark's import belongs to dependencies, [bench] or [ray]")
    assert not problems, "\n".join(problems)


def test_the_walk_sees_the_imports_it_checks() -> None:
    """The walk itself: it finds the package's main imports and skips the repository's own modules."""
    imports = _imports()
    assert {("rein2_tiers", n) for n in ("torch", "stable_baselines3", "pydantic", "yaml")} <= set(imports)
    assert not {top for _, top in imports} & (LOCAL | {"race_referee", "bad_input", "factory_helpers"})
