"""The docs stay true: the config reference is generated from the schema, the README's commands exist."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import ROOT


def test_config_reference_is_up_to_date() -> None:
    spec = importlib.util.spec_from_file_location("gen_config_docs", ROOT / "scripts" / "gen_config_docs.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    render = module.render
    assert (ROOT / "docs" / "config.md").read_text() == render(), "run: python scripts/gen_config_docs.py"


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
    """How CI builds the site (``.ci/run`` runs only the test command): ``mkdocs build --strict``."""
    out = _mkdocs(ROOT, tmp_path / "site")
    assert out.returncode == 0, out.stdout + out.stderr
    assert (tmp_path / "site" / "usage" / "index.html").is_file()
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
