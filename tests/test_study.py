"""rein2_tiers.study: study file, overrides, metrics, CLI; a whole study interrupted, resumed, skipped."""

from __future__ import annotations

import csv
import json
import shutil
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from conftest import ROOT, tiny_dict

from rein2_tiers.cli import main as rein2
from rein2_tiers.config import load_config
from rein2_tiers.errors import ConfigError
from rein2_tiers.study import api, metrics, overrides, schema, trials
from rein2_tiers.study.transfer import is_transfer

st = SimpleNamespace(
    apply_override=overrides.apply_override,
    build_trials=trials.build_trials,
    load_study=schema.load_study,
    summarise_leaf=metrics.summarise_leaf,
    downsample=metrics.downsample,
    MAX_CSV_ROWS=metrics.MAX_CSV_ROWS,
    TrialBusy=trials.TrialBusy,
    is_locked=trials.is_locked,
    trial_lock=trials.trial_lock,
)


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


def test_a_trailing_window_ends_at_the_snapshot() -> None:
    """``window_kind: trailing`` reads (t - w, t]: nothing after t; the centred default is unchanged."""
    meta = np.arange(1, 201, dtype=float)
    cols = {"meta_step": meta, "inner_steps": meta, "inner/score": meta, "inner/best": meta}
    trailing = st.summarise_leaf(cols, "inner", [100], 50, None, kind="trailing")["snapshots"][0]
    assert trailing["score"] == pytest.approx(np.mean(np.arange(51, 101))) and trailing["rows"] == 50
    assert trailing["window"] == [50, 100]
    centred = st.summarise_leaf(cols, "inner", [100], 50, None)["snapshots"][0]
    assert centred["score"] == pytest.approx(np.mean(np.arange(75, 125))) and centred["window"] == [75, 125]
    cols["inner/score"] = np.where(meta > 100, 1e6, meta)  # a look-ahead would see the jump
    assert st.summarise_leaf(cols, "inner", [100], 50, None, kind="trailing")["snapshots"][0]["score"] < 101


def _write_study(path: Path, name: str, groups: list[dict[str, object]]) -> Path:
    path.write_text(yaml.safe_dump({"name": name, "trials": groups}, sort_keys=False))
    return path


@pytest.mark.slow
def test_quick_study_is_interrupted_resumed_and_skipped(tmp_path: Path) -> None:
    """2 CartPole trials in 2 worker processes: seed 1 interrupted (a shorter budget first), then the
    whole study (seed 0 new, seed 1 resumed from its checkpoint), then the same command (skipped)."""
    group = {"config": "configs/cartpole_ppo_dqn.yaml", "seeds": [0, 1], "snapshots": [16, 32], "window": 16}
    short = _write_study(tmp_path / "short.yaml", "quick", [{**group, "meta_steps": 16, "snapshots": [16]}])
    full = _write_study(tmp_path / "quick.yaml", "quick", [{**group, "meta_steps": 32}])
    log = lambda _: None  # noqa: E731
    _, first = api.run_study(short, workers=0, only=["*-s1"], results=tmp_path, log=log)
    assert first == {"cartpole_ppo_dqn-base-s1": "ok"}, first
    _, second = api.run_study(full, workers=2, results=tmp_path, log=log)
    assert set(second.values()) == {"ok"} and len(second) == 2, second
    out = tmp_path / "quick"
    assert json.loads((out / "cartpole_ppo_dqn-base-s1.json").read_text())["resumed_from"] == 16
    assert json.loads((out / "cartpole_ppo_dqn-base-s0.json").read_text())["resumed_from"] is None
    _, third = api.run_study(full, workers=2, results=tmp_path, log=log)
    assert set(third.values()) == {"skipped"}, third
    for seed in (0, 1):
        trial = f"cartpole_ppo_dqn-base-s{seed}"
        summary = json.loads((out / f"{trial}.json").read_text())
        snaps = summary["leaves"]["inner"]["snapshots"]
        assert [s["meta_step"] for s in snaps] == [16, 32] and all(s["score"] is not None for s in snaps)
        assert summary["meta_steps"] >= 32 and summary["inner_steps"] > 0
        with open(out / f"{trial}.csv") as f:
            rows = list(csv.DictReader(f))
        assert 0 < len(rows) <= st.MAX_CSV_ROWS and set(rows[0]) >= {
            "meta_step",
            "inner_steps",
            "score",
            "best",
        }
        assert (out / "runs" / trial / "checkpoint").is_dir()
    report = (out / "report.md").read_text()
    assert "| base | 0, 1 |" in report and "Unfinished trials (0 of 2)" in report, report
    assert "paper @" not in report  # snapshots 16 and 32 are none of the paper's


@pytest.mark.parametrize("name", ["cp_a2c_early", "factory_tune"])
def test_committed_reports_rebuild_byte_equal(tmp_path: Path, name: str) -> None:
    """``rein2 study report`` on a copy of the committed trials.csv alone writes the committed reports."""
    src = ROOT / "benchmarks" / "results" / name
    dst = tmp_path / name
    dst.mkdir()
    shutil.copy(src / "trials.csv", dst)
    study = ROOT / "benchmarks" / "studies" / f"{name}.yaml"
    assert rein2(["study", "report", str(study), "--results", str(tmp_path)]) == 0
    reports = sorted(p.name for p in src.glob("*report.md"))
    assert reports == (["factory_report.md", "report.md"] if "factory" in name else ["report.md"])
    for report in reports:
        assert (dst / report).read_text() == (src / report).read_text(), report


def test_status_lists_every_committed_trial_as_finished(capsys: pytest.CaptureFixture[str]) -> None:
    assert rein2(["study", "status", str(ROOT / "benchmarks" / "studies" / "cp_a2c_early.yaml")]) == 0
    rows = [line.split("\t") for line in capsys.readouterr().out.splitlines()]
    assert rows and all(state == "finished" for _, state, _ in rows), rows


def test_a_bad_study_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\ntrials: [{config: configs/tiny_two_tier.yaml, seeds: [0], sead: 1}]\n")
    assert rein2(["study", "run", str(path), "--results", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("rein2 study: error:") and "sead: unknown key" in err and "\n" not in err


def _yaml_blocks(text: str) -> list[str]:
    return [b.split("```", 1)[0] for b in text.split("```yaml\n")[1:]]


def test_documented_study_files_are_valid(tmp_path: Path) -> None:
    """The README's study, the docstring's and the bundled ones build their trials."""
    doc = (schema.__doc__ or "").split("A study file")[1].split("\n\n", 1)[1].split("\n\nAn override")[0]
    docs = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    texts = [b for d in docs for b in _yaml_blocks(d.read_text()) if "trials:" in b]
    texts.append("\n".join(x[4:] for x in doc.splitlines()))
    assert len(texts) >= 2  # docs/guide/studies.md's and the docstring's at least
    paths = []
    for i, text in enumerate(texts):
        paths.append(tmp_path / f"doc{i}.yaml")
        paths[-1].write_text(text)
    bundled = sorted((ROOT / "benchmarks" / "studies").glob("*.yaml"))
    bundled = [p for p in bundled if not is_transfer(p)]  # tests/test_study_transfer.py has those
    for path in [*paths, *bundled]:
        assert st.build_trials(st.load_study(path), path), path


def test_a_trial_is_trained_by_one_process_at_a_time(tmp_path: Path) -> None:
    run_dir = tmp_path / "runs" / "t-base-s0"
    run_dir.parent.mkdir()
    assert not st.is_locked(run_dir)
    with st.trial_lock(run_dir):
        assert st.is_locked(run_dir)
        with pytest.raises(st.TrialBusy, match="another process"), st.trial_lock(run_dir):
            pass
    assert not st.is_locked(run_dir)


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
            "-m",
            "rein2_tiers.cli",
            "study",
            "run",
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
        assert st.is_locked(run_dir), "the worker should be training"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    deadline = time.time() + 60
    while st.is_locked(run_dir) and time.time() < deadline:
        time.sleep(0.5)
    assert not st.is_locked(run_dir), "an orphaned worker is still training"


def test_a_stopped_study_starts_none_of_its_queued_trials(tmp_path: Path) -> None:
    """SIGTERM to the study's process group (``kill -- -PGID``): its worker checkpoints the trial it
    trains and refuses the queued ones, which it used to start after the stop."""
    import os
    import signal
    import subprocess
    import time

    data = tiny_dict()
    data["train"].update(meta_steps=100_000, checkpoint_every=50)
    (tmp_path / "c.json").write_text(__import__("json").dumps(data))
    body = f"name: stop\ntrials:\n  - config: {tmp_path / 'c.json'}\n    seeds: [0, 1, 2]\n"
    study = _study(tmp_path, body)
    runs = tmp_path / "out" / "stop" / "runs"
    cmd = [sys.executable, "-m", "rein2_tiers.cli", "study", "run", str(study), "--workers", "1"]
    proc = subprocess.Popen(
        [*cmd, "--results", str(tmp_path / "out")],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.time() + 120
        while not (runs / "c-base-s0" / "checkpoint").is_dir() and time.time() < deadline:
            time.sleep(0.2)
        assert st.is_locked(runs / "c-base-s0"), "the worker should be training seed 0"
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait()
    deadline = time.time() + 60
    while time.time() < deadline:  # until the whole group (the worker too) has gone
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.5)
    else:
        pytest.fail("the study's worker outlived the stop by a minute")
    assert not (runs / "c-base-s1").exists(), "a queued trial started after the stop"
    assert (runs / "c-base-s0" / "checkpoint").is_dir()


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
            "mc_settle_tune",
            "mountaincar_ppo_dqn_linear_wide_settle",
            "mountaincar_ppo_dqn_linear_wide_best-pop_decay0-s0",
        ),
        (
            "mc_settle_tune",
            "mountaincar_a2c_dqn_linear_wide_settle",
            "mountaincar_a2c_dqn_linear_wide_best-pop_std12_decay0-s0",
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


def test_a_trailing_study_is_not_finished_by_a_centred_result(tmp_path: Path) -> None:
    """The window kind is part of what a finished trial must match (old JSONs have none: centred)."""
    body = "name: w\ntrials: [{config: configs/tiny_two_tier.yaml, seeds: [0], window_kind: trailing}]"
    path = _study(tmp_path, body)
    (trial,) = st.build_trials(st.load_study(path), path)
    assert trial.window_kind == "trailing"
    summary = {"config_hash": trial.config_hash, "snapshots": list(trial.snapshots), "window": trial.window}
    (tmp_path / f"{trial.id}.json").write_text(json.dumps(summary))
    assert trials.trial_status(trial, tmp_path) == "changed"
    (tmp_path / f"{trial.id}.json").write_text(json.dumps({**summary, "window_kind": "trailing"}))
    assert trials.trial_status(trial, tmp_path) == "finished"
    with pytest.raises(ConfigError, match="window_kind"):
        st.load_study(_study(tmp_path, body.replace("trailing", "ahead")))
