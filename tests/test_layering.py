"""The layers of docs/architecture.md hold: imports only go down, no module cycles, light config.

An ``ast`` walk over every module of the package (function-level and ``TYPE_CHECKING``
imports included: a type-only import is still a dependency).
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import networkx as nx
import pytest
from conftest import ROOT

PACKAGE = ROOT / "rein2_tiers"

# Lowest first. A module may import from its own layer or any layer below it, never above.
# (The package ``__init__`` is the public surface over all of them and is not in a layer.)
LAYERS: list[set[str]] = [
    {"errors", "types", "stdout"},
    {"config", "paper_values", "rundir"},
    {"registry"},
    {"hierarchy", "strategies", "learners", "inner", "prepared"},
    {"evaluation"},
    {"envs"},
    {"training"},
    {"wiring", "memory"},
    {"run", "loop", "run_context", "resume", "resume_config", "overview", "transfer", "race"},
    {"study", "plot", "experiments", "bench"},
    {"cli"},
]
LAYER_OF = {part: i for i, parts in enumerate(LAYERS) for part in parts}
MAX_LINES = 400


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts[:-1]) if rel.name == "__init__" else list(rel.parts)
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The package modules that ``name`` imports (``from pkg import sub`` resolves to ``pkg.sub``)."""
    found: set[str] = set()
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                base = ".".join([*parts[: len(parts) - node.level + 1], base])
            for alias in node.names:
                found.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base)
    return {m for m in found if m in MODULES and m != name}


def _layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYER_OF.get(parts[1]) if len(parts) > 1 else None


def test_every_module_is_in_a_layer() -> None:
    missing = [m for m in MODULES if m != "rein2_tiers" and _layer(m) is None]
    assert not missing, f"add these to LAYERS (and to docs/architecture.md): {missing}"


def test_no_import_goes_up_a_layer() -> None:
    upward = []
    for name, path in MODULES.items():
        if name == "rein2_tiers":
            continue
        own = _layer(name)
        for target in _imports(name, path):
            theirs = _layer(target)
            if theirs is None or (own is not None and theirs > own):
                upward.append(f"{name} -> {target}")
    assert not upward, "imports against the layer order:\n" + "\n".join(upward)


def test_no_cycles_between_modules() -> None:
    graph = nx.DiGraph()
    for name, path in MODULES.items():
        graph.add_node(name)
        graph.add_edges_from((name, t) for t in _imports(name, path) if t != "rein2_tiers")
    cycles = list(nx.simple_cycles(graph))
    assert not cycles, f"module import cycles: {cycles}"


def _documented_layers() -> dict[int, set[str]]:
    """The layer block of docs/architecture.md: ``N  name.py  dir/  ...`` (names in its first 32 columns)."""
    text = (ROOT / "docs" / "architecture.md").read_text()
    block = text.split("## Layers", 1)[1].split("```", 2)[1]
    layers: dict[int, set[str]] = {}
    current = None
    for line in block.splitlines():
        if line[:3].strip().isdigit():
            current = int(line[:3])
        if current is not None:
            layers.setdefault(current, set()).update(re.findall(r"([a-z_]+)(?:\.py|/)", line[3:32]))
    return layers


def test_the_documented_layer_table_is_layers() -> None:
    documented = _documented_layers()
    assert documented == dict(enumerate(LAYERS)), (
        f"docs/architecture.md's layer table {documented} != LAYERS {dict(enumerate(LAYERS))}"
    )


def _defines(path: Path, attr: str) -> bool:
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)) and node.name == attr:
            return True
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == attr for t in node.targets
        ):
            return True
    return False


def test_registry_string_targets_exist_in_a_layer() -> None:
    """The registry's lazy ``"module:attr"`` targets are imports too: each names a module of a layer
    (above the registry: that is why they are strings) that defines the attribute."""
    from rein2_tiers import registry

    own = [t for table in registry._TABLES.values() for t in table.values() if isinstance(t, str)]
    ours = [t for t in own if t.startswith("rein2_tiers.")]
    assert ours, "the registry names no rein2_tiers targets: the test reads the wrong table"
    for target in ours:
        module, attr = target.split(":")
        assert module in MODULES, f"registry target {target}: no module {module}"
        assert _layer(module) is not None, f"registry target {target}: {module} is in no layer"
        assert _layer(module) > LAYER_OF["registry"], f"{target} could be a plain import"
        assert _defines(MODULES[module], attr), f"registry target {target}: {module} defines no {attr}"


def test_modules_stay_small() -> None:
    big = {n: len(p.read_text().splitlines()) for n, p in MODULES.items()}
    assert not {n: k for n, k in big.items() if k > MAX_LINES}, f"split modules over {MAX_LINES} lines"


@pytest.mark.slow
def test_config_and_hierarchy_load_neither_torch_nor_sb3() -> None:
    """One fresh interpreter: ``import rein2_tiers.config`` runs the package ``__init__`` too."""
    heavy = ("torch", "stable_baselines3", "pettingzoo", "ray")
    code = "import sys, rein2_tiers.config, rein2_tiers.hierarchy; "
    code += f"print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]", f"the light imports loaded {out.stdout.strip()}"


def test_public_names_resolve() -> None:
    """Every name of ``__all__`` resolves (lazily, through the package ``__getattr__``)."""
    import rein2_tiers

    for name in rein2_tiers.__all__:
        assert getattr(rein2_tiers, name) is not None
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        rein2_tiers.nothing  # noqa: B018


BENCHMARK_SCRIPTS, BENCHMARK_LINES = 12, 100


def test_scripts_stay_small() -> None:
    """Example and helper scripts stay under the module limit; a benchmark script is thin (argparse,
    one package call, print): at most 12 of them, each at most 100 lines, the work in the package."""
    scripts = [p for folder in ("examples", "scripts") for p in sorted((ROOT / folder).glob("*.py"))]
    bench = sorted((ROOT / "benchmarks").glob("*.py"))
    assert scripts and bench, "the test reads the wrong folders"
    big = {str(p.relative_to(ROOT)): len(p.read_text().splitlines()) for p in scripts}
    assert not {n: k for n, k in big.items() if k > MAX_LINES}, f"split scripts over {MAX_LINES} lines"
    assert len(bench) <= BENCHMARK_SCRIPTS, (
        f"{len(bench)} benchmark scripts: move their work into the package"
    )
    long = {p.name: n for p in bench if (n := len(p.read_text().splitlines())) > BENCHMARK_LINES}
    assert not long, (
        f"benchmark scripts over {BENCHMARK_LINES} lines (move the work into the package): {long}"
    )
