"""``rein2 study tune``: a search file, the search (one point pruned), resume after Ctrl-C, Ray."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from conftest import ROOT

from rein2_tiers.errors import ConfigError
from rein2_tiers.study.search import load_search
from rein2_tiers.study.tune import JOURNAL, open_search, tune

pytest.importorskip("optuna")

SEARCH = """\
name: tiny_search
trials:
  - config: {root}/configs/tiny_two_tier.yaml
    seeds: [0, 1]
    meta_steps: 16
    window: 4
    window_kind: trailing
search:
  n_trials: 4
  space:
    nodes.meta.learner.kwargs.learning_rate: {{float: [1.0e-4, 1.0e-2], log: true}}
    nodes.meta.outer.action_scale: {{float: [0.5, 2.0]}}
    nodes.meta.learner.kwargs.n_epochs: {{int: [1, 3]}}
    nodes.meta.outer.observation: {{categorical: [difference, zeros]}}
  sampler: {{seed: 0, n_startup_trials: 2}}
  pruner: {{n_startup_trials: 1, every: 4}}
"""


def _search(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "search.yaml"
    path.write_text(SEARCH.format(root=ROOT))
    return path


def _points(out: Path) -> list[dict[str, Any]]:
    return [json.loads(p.read_text()) for p in sorted((out / "points").glob("t*.json"))]


def _same(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> None:
    keys = ("number", "state", "value", "per_seed", "params", "intermediate")
    assert [{k: p[k] for k in keys} for p in a] == [{k: p[k] for k in keys} for p in b]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The tiny search, four points in this process, start to end."""
    folder = tmp_path_factory.mktemp("tune")
    out, _ = tune(_search(folder), workers=0, results=folder / "results", log=lambda _: None)
    return out


@pytest.mark.parametrize(
    ("edit", "error"),
    [
        (
            ("{{float: [1.0e-4, 1.0e-2], log: true}}", "{{float: [0.0, 1.0], log: true}}"),
            r"log needs .*low > 0",
        ),
        (
            ("{{int: [1, 3]}}", "{{int: [3, 1]}}"),
            r"space\.nodes\.meta\.learner\.kwargs\.n_epochs.*low must be below",
        ),
        (("{{categorical: [difference, zeros]}}", "{{categorical: [a], float: [0, 1]}}"), "exactly one of"),
        (("n_trials: 4", "n_trial: 4"), r"search\.n_trial: unknown key"),
        (("nodes.meta.outer.action_scale", "nodes.nowhere.x"), "no entry with id"),
        (("nodes.meta.outer.observation", "nodes.meta.outer.observatio"), "invalid config"),
        (("seeds: [0, 1]", "seeds: [0, 1]\n    variants: {{a: {{seed: 1}}}}"), "no variants"),
        (
            ("n_trials: 4", "n_trials: 4\n  objective: {{snapshot: 3}}"),
            r"objective\.snapshot: 3 is not in \[16\]",
        ),
    ],
)
def test_a_bad_search_file_is_one_error_naming_the_key(
    tmp_path: Path, edit: tuple[str, str], error: str
) -> None:
    path = _search(tmp_path)
    path.write_text(SEARCH.replace(*edit).format(root=ROOT))
    with pytest.raises(ConfigError, match=error):
        load_search(path)


def test_the_search_prunes_records_and_reports(uninterrupted: Path) -> None:
    points = _points(uninterrupted)
    assert [p["number"] for p in points] == [0, 1, 2, 3]
    states = [p["state"] for p in points]
    assert "pruned" in states and "complete" in states, states
    for p in points:
        if p["state"] == "complete":  # the value is the mean over the seeds of the trial JSONs' snapshot
            snaps = [json.loads((uninterrupted / f"{s}.json").read_text()) for s in p["seeds"]]
            scores = [s["leaves"]["inner"]["snapshots"][-1]["score"] for s in snaps]
            assert p["per_seed"] == scores and p["value"] == pytest.approx(sum(scores) / 2)
            assert max(map(int, p["intermediate"])) == 32  # reported through both seeds (16 + 16)
        else:  # stopped early: fewer meta-steps reported, no value, seed 1 never trained
            assert p["value"] is None and max(map(int, p["intermediate"])) < 32
            assert not (uninterrupted / f"{p['seeds'][-1]}.json").exists()
    report = (uninterrupted / "report.md").read_text()
    assert "(3 complete, 1 pruned, 0 failed) of 4" in report or "pruned" in report
    assert len(report.splitlines()) == 6 + len(points)


def test_ctrl_c_then_the_same_command_continues_the_search(tmp_path: Path, uninterrupted: Path) -> None:
    """Ctrl-C in the last point that completes, rerun: it resumes; all equals an uninterrupted search.

    The point is read off the uninterrupted search on this machine: another CPU's rounding can prune
    a point that completes here (point 2 ties the median at step 4), and a pruned point never reaches
    the checkpoint the interruption waits for. Point 0 is never pruned (the pruner's startup point).
    """
    before = _points(uninterrupted)
    target = max(p["number"] for p in before if p["state"] == "complete")
    path = _search(tmp_path)
    results = tmp_path / "results"
    cmd = [
        sys.executable,
        "-m",
        "rein2_tiers.cli",
        "study",
        "tune",
        str(path),
        "--workers",
        "0",
        "--results",
        str(results),
    ]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    trial = f"tiny_two_tier-t{target:04d}-s0"
    run = results / "tiny_search" / "runs" / trial
    deadline = time.time() + 300
    log = run / "meta_steps" / "progress.csv"  # past meta-step 8's checkpoint (checkpoint_every: 8)
    while proc.poll() is None and time.time() < deadline:
        if log.is_file() and len(log.read_text().splitlines()) >= 11:
            break
        time.sleep(0.01)  # a tiny point runs in a few hundred ms: look often
    assert proc.poll() is None, f"the search ended before {trial} passed its meta-step-8 checkpoint"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()[-2000:]
    assert b"rerun the same command" in err
    out = results / "tiny_search"
    assert [p["number"] for p in _points(out)] == list(range(target))
    _, _, study = open_search(path, results)
    earlier = [p["state"].upper() for p in before[:target]]
    assert [t.state.name for t in study.trials] == [*earlier, "RUNNING"]
    out2, _ = tune(path, workers=0, results=results, log=lambda _: None)
    _same(_points(out2), _points(uninterrupted))
    resumed = json.loads((out / f"{trial}.json").read_text())
    assert resumed["resumed_from"] is not None and resumed["resumed_from"] >= 8
    assert (out / "report.md").read_text() == (uninterrupted / "report.md").read_text()
    # the journal is not committed: without it, the points rebuild the Optuna study
    (out / JOURNAL).unlink()
    _, _, rebuilt = open_search(path, results)
    assert [t.state.name for t in rebuilt.trials] == [p["state"].upper() for p in _points(out)]
    assert rebuilt.best_value == max(p["value"] for p in _points(out) if p["value"] is not None)


@pytest.mark.ray
def test_points_as_ray_tasks_match_the_local_search(tmp_path: Path, uninterrupted: Path) -> None:
    """Two points at once on a local Ray: the sampler's startup points and their values equal local ones."""
    out, _ = tune(
        _search(tmp_path), ray=True, workers=2, results=tmp_path / "r", n_trials=2, log=lambda _: None
    )
    _same(_points(out), _points(uninterrupted)[:2])


def test_documented_and_bundled_search_files_are_valid(tmp_path: Path) -> None:
    """The guide's search file, search.py's docstring and benchmarks/searches/*.yaml load and build."""
    import rein2_tiers.study.search as search_module

    doc = (ROOT / "docs" / "guide" / "tuning.md").read_text().split("```yml\n")[1].split("```")[0]
    body = (
        (search_module.__doc__ or "").split("every key is checked, like a study's:\n\n")[1].split("\n\n")[0]
    )
    texts = [doc, "\n".join(x[4:] for x in body.splitlines())]
    paths = [tmp_path / f"doc{i}.yaml" for i in range(len(texts))]
    for path, text in zip(paths, texts, strict=True):
        path.write_text(text.replace("configs/", f"{ROOT}/configs/"))
    bundled = sorted((ROOT / "benchmarks" / "searches").glob("*.yaml"))
    assert len(bundled) >= 3
    for path in [*paths, *bundled]:
        assert load_search(path).search.space, path


def test_also_gives_more_paths_the_same_value(tmp_path: Path) -> None:
    from rein2_tiers.study.search import point_trials

    path = _search(tmp_path)
    also = "{{categorical: [8, 16], also: [nodes.meta.learner.kwargs.batch_size]}}"
    path.write_text(
        SEARCH.replace(
            "{{int: [1, 3]}}", "{{int: [1, 3]}}\n    nodes.meta.learner.kwargs.n_steps: " + also
        ).format(root=ROOT)
    )
    search = load_search(path)
    params = {"nodes.meta.learner.kwargs.n_steps": 16, "nodes.meta.outer.action_scale": 1.5}
    trials = point_trials(search, path, "t0000", params)
    assert [t.id for t in trials] == ["tiny_two_tier-t0000-s0", "tiny_two_tier-t0000-s1"]
    kwargs = trials[0].config.hierarchy.nodes[0].learner.kwargs
    assert kwargs["n_steps"] == kwargs["batch_size"] == 16
    assert trials[0].config.hierarchy.nodes[0].outer.action_scale == 1.5
