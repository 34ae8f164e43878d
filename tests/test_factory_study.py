"""rein2_tiers.study.factory on a tiny real study: a factory, its frozen-top control and a two-tier run."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
from conftest import ROOT

from rein2_tiers.cli import main as rein2
from rein2_tiers.study import factory as factory_study
from rein2_tiers.study import open_study

STUDY = f"""
name: tiny_factory
factory_report: true
trials:
  - config: {ROOT}/configs/tiny_three_tier.yaml
    label: factory
    seeds: [0]
    meta_steps: 12
    paper: null
    overrides: {{train.schedule: simultaneous}}
    variants:
      learning: {{}}
      frozen: {{train.frozen: [top]}}
  - config: {ROOT}/configs/tiny_two_tier.yaml
    label: solo
    seeds: [0]
    meta_steps: 12
    paper: null
"""


def test_factory_report_lines_up_tasks_and_keeps_the_tops(tmp_path: Path) -> None:
    study = tmp_path / "tiny.yaml"
    study.write_text(STUDY)
    code = rein2(["study", "run", str(study), "--workers", "0", "--results", str(tmp_path / "results")])
    assert code == 0
    out = tmp_path / "results" / "tiny_factory"
    report = (out / "factory_report.md").read_text()
    for condition in ("factory/learning", "factory/frozen", "solo"):
        assert f"| {condition} | CartPole-v1 |" in report  # every leaf is the task CartPole-v1
    assert "| factory/learning | mid_ppo |" in report and "| factory/learning | top |" in report
    kept = sorted(p.name for p in (out / "models").iterdir())
    assert kept == ["factory-frozen-s0-top.zip", "factory-learning-s0-top.zip"]  # two tiers: none
    s = open_study(study, tmp_path / "results")
    records = factory_study.collect(s.study, s.trials, s.out)
    leaves = {(r["condition"], r["leaf"]) for r in records}
    assert ("solo", "inner") in leaves and ("factory/learning", "cart_c") in leaves
    for r in records:  # the leaf's own inner steps: a factory leaf's are a share of the run's
        assert r["steps"][-1] > 0 and np.isfinite(r["last_quarter"])


def test_task_names_carry_physics() -> None:
    entry = {"env_id": "CartPoleFamily-v0", "env_kwargs": {"length": 0.75, "force_mag": 14.0}}
    assert factory_study.task_name(entry) == "CartPoleFamily-v0 force_mag=14 length=0.75"
    assert factory_study.task_name({"env_id": "CartPole-v1"}) == "CartPole-v1"


def test_mean_within_a_step_budget() -> None:
    steps = np.array([10.0, 20.0, 30.0])
    assert factory_study.mean_within(steps, np.array([1.0, 2.0, 9.0]), 20) == 1.5


def test_the_factory_report_pairs_the_learning_top_with_the_frozen_one(tmp_path: Path) -> None:
    """From the committed factory_cartpole table alone: learning minus frozen, paired by seed and task."""
    dst = tmp_path / "factory_cartpole"
    dst.mkdir()
    shutil.copy(ROOT / "benchmarks/results/factory_cartpole/trials.csv", dst)
    study = ROOT / "benchmarks/studies/factory_cartpole.yaml"
    assert rein2(["study", "report", str(study), "--results", str(tmp_path)]) == 0
    report = (dst / "factory_report.md").read_text()
    assert (
        "| factory/learning_top - factory/frozen_top | 18 | -7.8 ± 33.8 | -7.2 ± 7.4 | -0.9 ± 27.6 | 3/6 |"
        in report
    )
