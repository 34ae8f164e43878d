"""benchmarks/study.py: the study file, overrides, metrics; a whole study interrupted, resumed, skipped."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, tiny_dict

from rein2_tiers.config import load_config
from rein2_tiers.errors import ConfigError

sys.path.insert(0, str(ROOT / "benchmarks"))
import paper_table
import study as st


def _study(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(body)
    return path


def test_overrides_by_index_id_and_child() -> None:
    data = tiny_dict()
    st.apply_override(data, "hierarchy.nodes.0.outer.observation", "zeros")
    st.apply_override(data, "nodes.inner.learner.net_arch", [8, 8])
    st.apply_override(data, "edges.inner.strategy.fraction", 0.1)
    st.apply_override(data, "nodes.meta.learner.kwargs.policy_kwargs.log_std_init", -1.0)
    st.apply_override(data, "train.n_envs", 2)
    nodes = data["hierarchy"]["nodes"]
    assert nodes[0]["outer"]["observation"] == "zeros"
    assert nodes[1]["learner"]["net_arch"] == [8, 8]
    assert data["hierarchy"]["edges"][0]["strategy"]["fraction"] == 0.1
    assert nodes[0]["learner"]["kwargs"]["policy_kwargs"] == {"log_std_init": -1.0}
    with pytest.raises(ConfigError, match=r"nodes\.nope.*no entry with id"):
        st.apply_override(data, "nodes.nope.env", "CartPole-v1")
    with pytest.raises(ConfigError, match="index 5 out of range"):
        st.apply_override(data, "hierarchy.nodes.5.env", "CartPole-v1")
    with pytest.raises(ConfigError, match="cannot go into a int"):
        st.apply_override(data, "seed.x", 1)


TINY = "name: x\ntrials: [{config: configs/tiny_two_tier.yaml, seeds: [0]%s}]"


@pytest.mark.parametrize(
    ("body", "match"),
    [
        (TINY % ", sead: 1", r"trials\[0\]\.sead: unknown key"),
        (TINY.replace("[0]", "[0, 0]") % "", r"trials\[0\]\.seeds: .*distinct"),
        (TINY.replace("[0]", "['1']") % "", r"trials\[0\]\.seeds\[0\]"),
        ("name: a/b\ntrials: [{config: c.yaml, seeds: [0]}]", r"\bname: String should match"),
        (TINY % ", paper: Pong/PPO", "unknown paper cell"),
        (TINY % ", snapshots: [99]", "after the last"),
        (TINY.replace("configs/tiny_two_tier", "nowhere") % "", r"trials\[0\]\.config: cannot read config"),
        (
            TINY % ", variants: {v: {train.nope: 1}}",
            r"variants\.v: invalid config: train\.nope: unknown",
        ),
        (TINY % ", variants: {v: {nodes.x.env: 1}}", r"trials\[0\]\.variants\.v\.nodes\.x\.env: .*no entry"),
    ],
)
def test_study_file_errors_name_the_key(tmp_path: Path, body: str, match: str) -> None:
    path = _study(tmp_path, body)
    with pytest.raises(ConfigError, match=match):
        st.build_trials(st.load_study(path), path)


def test_trials_are_config_x_variant_x_seed(tmp_path: Path) -> None:
    path = _study(
        tmp_path,
        "name: x\ntrials:\n  - config: configs/cartpole_ppo_dqn.yaml\n    seeds: [0, 2]\n"
        "    meta_steps: 100\n    variants: {paper: , zeros: {nodes.meta.outer.observation: zeros}}\n",
    )
    trials = st.build_trials(st.load_study(path), path)
    assert [t.id for t in trials] == [
        "cartpole_ppo_dqn-paper-s0",
        "cartpole_ppo_dqn-paper-s2",
        "cartpole_ppo_dqn-zeros-s0",
        "cartpole_ppo_dqn-zeros-s2",
    ]
    assert trials[2].config.hierarchy.nodes[0].outer.observation == "zeros"
    assert trials[1].config.seed == 2 and trials[1].config.train.meta_steps == 100
    assert trials[0].snapshots == (100,) and trials[0].paper == "CartPole-v1/PPO"
    assert len({t.config_hash for t in trials}) == 4


def test_snapshot_window_and_downsampling() -> None:
    n = 1200
    meta = np.arange(1, n + 1, dtype=float)
    score = meta.copy()
    cols = {
        "meta_step": meta,
        "inner_steps": meta * 10,
        "inner/score": score,
        "inner/best": np.maximum.accumulate(score),
        "meta/reward": score,
    }
    leaf = st.summarise_leaf(cols, "inner", [100, 1200], 50, threshold=475.0)
    first, last = leaf["snapshots"]
    assert first["score"] == pytest.approx(np.mean(np.arange(75, 125))) and first["rows"] == 50
    assert first["inner_steps"] == 1000 and first["best"] == 100
    assert last["rows"] == 26  # [1175, 1225) is cut at the end of the run, 1200
    assert leaf["first_solved"]["generated"] == {"meta_step": 475, "inner_steps": 4750}
    text = st.downsample(cols, ["inner"], ["meta"]).splitlines()
    assert text[0] == "meta_step,inner_steps,score,best,reward"
    assert len(text) - 1 == st.MAX_CSV_ROWS
    assert text[-1].split(",")[:2] == ["1200", "12000"]


@pytest.mark.slow
def test_quick_study_is_interrupted_resumed_and_skipped(tmp_path: Path) -> None:
    """``paper_table.py --quick``: 2 CartPole trials in 2 worker processes (the CI check)."""
    paper_table.quick(tmp_path, workers=2, log=lambda _: None)
    report = (tmp_path / "quick" / "report.md").read_text()
    assert "paper @" not in report  # snapshots 16 and 32 are none of the paper's


def _yaml_blocks(text: str) -> list[str]:
    return [b.split("```", 1)[0] for b in text.split("```yaml\n")[1:]]


def test_documented_study_files_are_valid(tmp_path: Path) -> None:
    """The documented study (docs/studies.md), the docstring's and the bundled ones build their trials."""
    doc = (st.__doc__ or "").split("A study file")[1].split("\n\n", 1)[1].split("\n\nAn override")[0]
    studies = (ROOT / "docs" / "studies.md").read_text()  # the README's study, moved with its section
    texts = [*_yaml_blocks(studies), "\n".join(x[4:] for x in doc.splitlines())]
    texts = [t for t in texts if "trials:" in t]
    assert len(texts) == 2
    (tmp_path / "readme.yaml").write_text(texts[0])
    (tmp_path / "doc.yaml").write_text(texts[1])
    bundled = sorted((ROOT / "benchmarks" / "studies").glob("*.yaml"))
    for path in [tmp_path / "readme.yaml", tmp_path / "doc.yaml", *bundled]:
        assert st.build_trials(st.load_study(path), path), path


def test_a_trial_is_trained_by_one_process_at_a_time(tmp_path: Path) -> None:
    run_dir = tmp_path / "runs" / "t-base-s0"
    run_dir.parent.mkdir()
    assert not st._is_locked(run_dir)
    with st._trial_lock(run_dir):
        assert st._is_locked(run_dir)
        with pytest.raises(st.TrialBusy, match="another process"), st._trial_lock(run_dir):
            pass
    assert not st._is_locked(run_dir)


def test_workers_stop_when_the_study_process_dies(tmp_path: Path) -> None:
    """A SIGKILLed study leaves no orphan training on: its worker checkpoints and exits."""
    import signal
    import subprocess
    import time

    data = tiny_dict()
    data["train"].update(meta_steps=100_000, checkpoint_every=50)
    (tmp_path / "c.json").write_text(__import__("json").dumps(data))
    study = _study(tmp_path, f"name: orphan\ntrials:\n  - config: {tmp_path / 'c.json'}\n    seeds: [0]\n")
    runs = tmp_path / "out" / "orphan" / "runs"
    proc = subprocess.Popen(
        [
            sys.executable,
            str(ROOT / "benchmarks" / "study.py"),
            str(study),
            "--workers",
            "1",
            "--results",
            str(tmp_path / "out"),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    run_dir = runs / "c-base-s0"
    try:
        deadline = time.time() + 120
        while not (run_dir / "checkpoint").is_dir() and time.time() < deadline:
            time.sleep(0.5)
        assert st._is_locked(run_dir), "the worker should be training"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    deadline = time.time() + 60
    while st._is_locked(run_dir) and time.time() < deadline:
        time.sleep(0.5)
    assert not st._is_locked(run_dir), "an orphaned worker is still training"


@pytest.mark.parametrize(
    ("study", "config", "trial_id"),
    [
        (
            "table1_mountaincar_full",
            "mountaincar_ppo_dqn_linear_wide_best",
            "mountaincar_ppo_dqn_linear_best-bound100_std12_recheck100-s10",
        ),
        (
            "table1_mountaincar_full",
            "mountaincar_a2c_dqn_linear_wide_best",
            "mountaincar_a2c_dqn_linear_best-bound100_recheck100-s10",
        ),
        (
            "table1_cartpole",
            "cartpole_ppo_dqn_linear_wide_best",
            "cartpole_ppo_dqn_linear_best-bound2_recheck100-s10",
        ),
        (
            "table1_cartpole",
            "cartpole_ppo_dqn_linear_recheck100_best",
            "cartpole_ppo_dqn_linear_best-recheck100-s10",
        ),
        (
            "table1_cartpole",
            "cartpole_ppo_dqn_linear_amsgrad_best",
            "cartpole_ppo_dqn_linear_best-recheck100_amsgrad-s10",
        ),
    ],
)
def test_bundled_variant_configs_are_the_held_out_study_variants(
    study: str, config: str, trial_id: str
) -> None:
    """Each bundled variant config (``*_wide_best``, ``*_recheck100_best``, ...) is its study variant."""
    path = ROOT / "benchmarks" / "studies" / f"{study}.yaml"
    trial = next(t for t in st.build_trials(st.load_study(path), path) if t.id == trial_id)
    bundled = load_config(ROOT / "configs" / f"{config}.yaml")
    ignore = {"name": True, "seed": True, "train": {"out_dir", "progress_bar", "log_formats"}}  # the study's
    assert trial.config.model_dump(exclude=ignore) == bundled.model_dump(exclude=ignore)
