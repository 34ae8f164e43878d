"""benchmarks/meta_throughput.py: real counts and rates, overrides applied, nothing left behind."""

from __future__ import annotations

import tempfile
from pathlib import Path

from conftest import CONFIGS, bench_script

mt = bench_script("meta_throughput")


def test_measure_reports_the_run_and_removes_it(tmp_path: Path) -> None:
    before = set(Path(tempfile.gettempdir()).glob("rein2_throughput_*"))
    overrides = {"nodes.meta.learner.kwargs.n_steps": 4, "evaluation.episodes": 2}
    m = mt.measure(str(CONFIGS / "tiny_two_tier.yaml"), 16, 2, 3, None, overrides, as_study=True)
    assert m["meta_steps"] == 16 and m["n_envs"] == 2 and m["seed"] == 3 and m["inner_steps"] > 0
    assert m["meta_per_s_cpu"] == m["meta_steps"] / m["cpu_s"] and m["overrides"] == overrides
    assert set(Path(tempfile.gettempdir()).glob("rein2_throughput_*")) == before
    assert "16 meta-steps" in mt.row(m, 150_000) and "150000 meta-steps" in mt.row(m, 150_000)


def test_main_keeps_runs_and_writes_json(tmp_path: Path) -> None:
    out = tmp_path / "m.jsonl"
    args = [str(CONFIGS / "tiny_two_tier.yaml"), "--meta-steps", "8", "--keep", str(tmp_path / "runs")]
    assert mt.main([*args, "--json", str(out), "--set", "evaluation.episodes=2", "--extrapolate", "0"]) == 0
    assert len(out.read_text().splitlines()) == 1
    assert list((tmp_path / "runs").glob("*/meta_steps/progress.csv"))
