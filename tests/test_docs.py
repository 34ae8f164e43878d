"""The docs stay true: the config reference is generated from the schema, the README's commands exist."""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest
from conftest import ROOT


def test_config_reference_is_up_to_date() -> None:
    render = runpy.run_path(str(ROOT / "scripts" / "gen_config_docs.py"))["render"]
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
