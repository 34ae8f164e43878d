"""examples/tutorial.py runs as written, in a folder of its own, and leaves what it says it makes:
a finished run, its curves, its prepared agent and the agent the bundled top generates for a new task."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT


@pytest.mark.slow
def test_the_tutorial_runs_and_writes_its_run_plot_prepared_agent_and_new_task_agent(tmp_path: Path) -> None:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "tutorial.py")],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    run = tmp_path / "tutorial_runs" / "tiny_two_tier"
    assert (run / "result.json").is_file()  # a finished run
    assert (tmp_path / "tutorial_runs" / "curves.png").stat().st_size > 1000
    assert (run / "prepared" / "inner.zip").is_file()
    assert "SB3's evaluate_policy" in out.stdout and "prepared agent" in out.stdout
    assert (tmp_path / "tutorial_runs" / "new_task_agent.zip").stat().st_size > 0  # rein2_tiers.generate
    assert "generated tutorial_runs/new_task_agent.zip" in out.stdout and "new-task agent" in out.stdout
    assert "Warning" not in out.stderr
