"""The docs stay true and findable: the config reference is generated from the schema, every page is
in the site's navigation and short enough to read, every picture is used, the README's links exist."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import ROOT


def _gen_config_docs() -> dict[str, object]:
    """scripts/gen_config_docs.py as a module (imported by path: scripts/ is not a package)."""
    spec = importlib.util.spec_from_file_location("gen_config_docs", ROOT / "scripts" / "gen_config_docs.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return vars(module)


def test_config_reference_is_up_to_date() -> None:
    render = _gen_config_docs()["render"]
    assert (ROOT / "docs" / "config.md").read_text() == render(), "run: python scripts/gen_config_docs.py"


def test_config_reference_types_are_its_own_words() -> None:
    """Types and bounds come from the annotations and Field() arguments, never pydantic's reprs."""
    from rein2_tiers.config import schema

    gen: dict[str, Any] = _gen_config_docs()

    def words(model: type, key: str) -> str:
        field = model.model_fields[key]  # type: ignore[attr-defined]
        return str(gen["type_words"](field.annotation, field.metadata))

    assert words(schema.TrainConfig, "n_envs") == "int, in [1, 1024]"
    assert words(schema.LearnerConfig, "net_arch") == "list of int, in [1, 16 384], or null"
    assert words(schema.OuterConfig, "aggregate") == "one of: `mean`, `min`, `weighted`"
    assert words(schema.ReferenceScores, "random") == "float, finite"
    assert words(schema.StrategyConfig, "fraction") == "float, in (0, 1], or null"
    text = gen["render"]()
    assert not [w for w in ("Annotated", "FieldInfo", "Pydantic", "metadata=", "typing.") if w in text]


def test_ci_runs_the_readme_test_command() -> None:
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    command = next(line for line in ci.splitlines() if "pytest" in line).strip()
    assert command in readme
    assert "pip install torch==2.13.0" in command


def test_readme_main_job_uses_a_bundled_config() -> None:
    readme = (ROOT / "README.md").read_text()
    assert "rein2 train configs/cartpole_ppo_dqn.yaml" in readme
    assert Path(ROOT / "configs" / "cartpole_ppo_dqn.yaml").exists()


@pytest.mark.slow
def test_two_tier_example_runs(tmp_path: Path) -> None:
    import subprocess
    import sys

    script = ROOT / "examples" / "two_tier_cartpole.py"
    out = subprocess.run(
        [sys.executable, str(script), "--meta-steps", "16"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    assert "prepared inner (CartPole-v1)" in out.stdout


def _mkdocs(root: Path, site: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    command = [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(root / "mkdocs.yml")]
    return subprocess.run([*command, "-d", str(site)], capture_output=True, text=True, env=env, timeout=300)


@pytest.mark.skipif(importlib.util.find_spec("mkdocs") is None, reason="mkdocs is in the [docs] extra")
def test_the_docs_site_builds_strict_and_a_dead_link_fails_it(tmp_path: Path) -> None:
    """How CI builds the site (the test command in ``.ci/run``): ``mkdocs build --strict``."""
    out = _mkdocs(ROOT, tmp_path / "site")
    assert out.returncode == 0, out.stdout + out.stderr
    assert (tmp_path / "site" / "guide" / "cli" / "index.html").is_file()
    assert (tmp_path / "site" / "record" / "table1" / "index.html").is_file()
    copy = tmp_path / "copy"  # the same settings, one page with a dead link: strict mode refuses it
    (copy / "docs").mkdir(parents=True)
    settings = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    settings.update(nav=["index.md"], theme={"name": "mkdocs"})
    (copy / "mkdocs.yml").write_text(yaml.safe_dump(settings))
    (copy / "docs" / "index.md").write_text("# x\n\n[gone](nope.md)\n")
    dead = _mkdocs(copy, tmp_path / "dead")
    assert dead.returncode != 0 and "nope.md" in dead.stdout + dead.stderr


def test_the_readme_links_only_to_files_that_exist() -> None:
    readme = (ROOT / "README.md").read_text()
    targets = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", readme)
    missing = [t for t in targets if not t.startswith("http") and not (ROOT / t).exists()]
    assert targets and not missing


PAGE_LIMIT = 600  # lines: a page one reads, not a notebook
README_LIMIT = 200


def _nav_pages(nav: object) -> list[str]:
    if isinstance(nav, str):
        return [nav]
    if isinstance(nav, list):
        return [page for item in nav for page in _nav_pages(item)]
    if isinstance(nav, dict):
        return [page for value in nav.values() for page in _nav_pages(value)]
    return []


def test_every_page_is_in_the_navigation_and_every_entry_is_a_page() -> None:
    nav = _nav_pages(yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"])
    pages = sorted(str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").rglob("*.md"))
    assert sorted(nav) == pages, (
        f"not in mkdocs.yml's nav: {set(pages) - set(nav)}; no such page: {set(nav) - set(pages)}"
    )
    assert len(nav) == len(set(nav))


def test_the_site_has_a_user_guide_and_a_research_record() -> None:
    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    sections = {
        key: _nav_pages(value) for item in nav if isinstance(item, dict) for key, value in item.items()
    }
    assert all(
        p.startswith("guide/") or p in ("config.md", "architecture.md") for p in sections["User guide"]
    )
    assert all(p.startswith("record/") for p in sections["Research record"])
    assert "guide/generate.md" in sections["User guide"]


def test_pages_and_readme_are_short_enough_to_read() -> None:
    long = {
        str(p.relative_to(ROOT)): n
        for p in (ROOT / "docs").rglob("*.md")
        if (n := len(p.read_text().splitlines())) > PAGE_LIMIT
    }
    assert not long, f"pages over {PAGE_LIMIT} lines: {long}"
    assert len((ROOT / "README.md").read_text().splitlines()) <= README_LIMIT


def test_every_picture_is_used_and_every_used_picture_exists() -> None:
    texts = [(ROOT / "README.md").read_text(), *(p.read_text() for p in (ROOT / "docs").rglob("*.md"))]
    used = {m for t in texts for m in re.findall(r"!\[[^\]]*\]\((?:\.\./)*(?:docs/)?img/([^)]+)\)", t)}
    present = {p.name for p in (ROOT / "docs" / "img").iterdir()}
    assert used <= present, f"missing pictures: {used - present}"
    assert present <= used, f"pictures no page shows (drop them): {present - used}"


def test_the_readme_shows_the_two_commands_exactly() -> None:
    readme = (ROOT / "README.md").read_text()
    assert (
        "pip install torch==2.13.0 && pip install -e . && rein2 train configs/cartpole_ppo_dqn.yaml\n"
        in readme
    )
    assert "pip install torch==2.13.0 && pip install -e '.[test]' && python -m pytest -q\n" in readme
