"""Every third-party import is declared in pyproject.toml, by the requirement set that installs it.

A library that is only there because something else pulled it in (sympy under torch, pydantic-core
under pydantic) works on the machine that has it and breaks a new venv the day its parent drops it.
So the imports of the package, its tests, examples, scripts and benchmarks are read with ``ast`` and
mapped to the distributions that provide them (``importlib.metadata``); each must be named in
pyproject: the package's by its dependencies or an extra, the rest by what ``.[test]`` (README's
test command) installs. An extra's import inside the package stays inside a function, so that
``pip install -e .`` alone imports every module.
"""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from collections.abc import Iterator
from importlib.metadata import packages_distributions
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
NAME = PROJECT["name"]
FOLDERS = ("rein2_tiers", "tests", "examples", "scripts", "benchmarks")


def _norm(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _names(requirements: list[str]) -> set[str]:
    """Distribution names of requirement strings, a self-reference (``pkg[a,b]``) replaced by its extras."""
    out: set[str] = set()
    for req in requirements:
        match = re.match(r"\s*([A-Za-z0-9._-]+)\s*(?:\[([^\]]*)\])?", req)
        assert match, req
        name, extras = _norm(match[1]), match[2]
        if name == _norm(NAME):
            for extra in extras.split(","):
                out |= _names(PROJECT["optional-dependencies"][extra.strip()])
        else:
            out.add(name)
    return out


CORE = _names(PROJECT["dependencies"])
EXTRAS = {extra: _names(reqs) for extra, reqs in PROJECT["optional-dependencies"].items()}
TESTED = CORE | EXTRAS["test"]


def _imports(path: Path) -> Iterator[tuple[str, int, bool]]:
    """(top-level module, line, whether at module level) of each absolute import in ``path``."""
    tree = ast.parse(path.read_text(), str(path))
    nested: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            nested |= {id(inner) for inner in ast.walk(node) if inner is not node}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            yield name.split(".")[0], node.lineno, id(node) not in nested


def _third_party(path: Path, module: str) -> bool:
    local = (path.parent / f"{module}.py").exists() or (path.parent / module).is_dir()
    return not (local or module in sys.stdlib_module_names or module in ("__future__", NAME))


def _sources() -> Iterator[Path]:
    for folder in FOLDERS:
        yield from sorted((ROOT / folder).rglob("*.py"))


def _problems(paths: Iterator[Path], package: Path) -> list[str]:
    """One line per undeclared import in ``paths``; files below ``package`` are the package's."""
    providers = packages_distributions()
    problems = []
    for path in paths:
        in_package = path.is_relative_to(package)
        for module, line, top_level in _imports(path):
            if not _third_party(path, module):
                continue
            where = f"{path.name}:{line}: {module}"
            dists = {_norm(d) for d in providers.get(module, [])}
            if not dists:
                problems.append(f"{where} is not installed by .[test]")
            elif in_package and not dists & CORE:
                if not any(dists & reqs for extra, reqs in EXTRAS.items() if extra != "test"):
                    problems.append(f"{where} ({', '.join(sorted(dists))}) is in no dependency or extra")
                elif top_level:
                    problems.append(f"{where} is an extra's library imported at module level")
            elif not dists & TESTED:
                problems.append(f"{where} ({', '.join(sorted(dists))}) is not declared for .[test]")
    return problems


def test_every_third_party_import_is_declared() -> None:
    assert _problems(_sources(), ROOT / NAME) == []


def test_undeclared_and_eager_optional_imports_are_named(tmp_path: Path) -> None:
    """A library only pydantic pulls in, anywhere, and an extra's library at a package module's top, are
    each one line; the extra's library inside a function, and a sibling module, are fine."""
    package = tmp_path / NAME
    package.mkdir()
    (package / "sibling.py").write_text("")
    lines = ["import optuna", "import sibling", "import numpy", "def f():", "    import ray"]
    lines.append("    import annotated_types")
    (package / "mod.py").write_text("\n".join(lines))
    (tmp_path / "script.py").write_text("import pydantic_core\nimport optuna\n")
    assert _problems(iter([package / "mod.py", tmp_path / "script.py"]), package) == [
        "mod.py:1: optuna is an extra's library imported at module level",
        "mod.py:6: annotated_types (annotated-types) is in no dependency or extra",
        "script.py:1: pydantic_core (pydantic-core) is not declared for .[test]",
    ]
