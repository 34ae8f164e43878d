"""Each kind of committed study reruns at HEAD in a tiny form and writes its table and its reports.

The tiny form is the committed study file itself with every trials entry cut to its first variant,
one seed and a few meta-steps, run into a temporary results folder: the same configs, the same code
path as the command its committed record came from. The table alone then makes the trials finished
and rebuilds the reports byte for byte.
"""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import ROOT

from rein2_tiers.cli import main as rein2
from rein2_tiers.study import metrics, outputs, record
from rein2_tiers.study.format import read_columns

STUDIES = ROOT / "benchmarks" / "studies"


def _tiny(src: Path, dst: Path, meta_steps: int = 8) -> Path:
    """``src`` with each trials entry cut to its first variant, its first seed and ``meta_steps``."""
    data: dict[str, Any] = yaml.safe_load(src.read_text())
    data.pop("record", None)
    for group in data["trials"]:
        group["seeds"] = group["seeds"][:1]
        group["meta_steps"], group["snapshots"], group["window"] = (
            meta_steps,
            [meta_steps // 2, meta_steps],
            4,
        )
        if "variants" in group:
            first = next(iter(group["variants"]))
            group["variants"] = {first: group["variants"][first]}
    dst.write_text(yaml.safe_dump(data, sort_keys=False))
    return dst


def _rows(out: Path) -> list[dict[str, str]]:
    with open(out / record.TABLE, newline="") as f:
        return list(csv.DictReader(f))


def _drop_trial_files(out: Path) -> None:
    """What a clone has of a committed study: its table and reports only."""
    for path in [*out.glob("*.json"), *out.glob("*.csv")]:
        if path.name != record.TABLE:
            path.unlink()
    shutil.rmtree(out / "runs")


def _run(study: Path, results: Path) -> int:
    return rein2(["study", "run", str(study), "--workers", "0", "--results", str(results)])


def test_a_table1_study_reruns_tiny_and_its_table_alone_rebuilds_the_report(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = _tiny(STUDIES / "table1_cartpole.yaml", tmp_path / "table1_cartpole.yaml")
    data = yaml.safe_load(study.read_text())
    data["trials"] = data["trials"][:2]  # two configs: PPO and its best formulation
    study.write_text(yaml.safe_dump(data, sort_keys=False))
    assert _run(study, tmp_path) == 0
    out = tmp_path / "table1_cartpole"
    rows = _rows(out)
    assert [r["trial"] for r in rows] == ["cartpole_ppo_dqn-base-s10", "cartpole_ppo_dqn_best-base-s10"]
    for row in rows:
        cols = read_columns(out / f"{row['trial']}.csv")
        trailing, _, inside = metrics.binned_window(cols["meta_step"], cols["score"], 8, 4, "trailing")
        assert inside and float(row["inner/trailing@8"]) == pytest.approx(trailing)
        assert row["inner/trailing_read@8"] == "*" and float(row["inner/inner_steps@8"]) > 0
        assert float(row["inner/prepared.mean"]) >= 0 and len(row["config_hash"]) == 16
    report = (out / "report.md").read_text()
    assert "Unfinished trials (0 of 2)" in report and "| base | 8 | 1 |" in report

    _drop_trial_files(out)
    capsys.readouterr()
    assert _run(study, tmp_path) == 0
    said = capsys.readouterr().out
    assert f"2 trials already recorded in {out / record.TABLE}; nothing to run" in said
    assert (out / "report.md").read_text() == report
    assert rein2(["study", "status", str(study), "--results", str(tmp_path)]) == 0
    assert capsys.readouterr().out.count("\tfinished\t") == 2

    # A row of another config hash is "changed"; rehash (a change that keeps behaviour) re-stamps it.
    table = out / record.TABLE
    digest = rows[0]["config_hash"]
    table.write_text(table.read_text().replace(digest, "0" * 15 + "a"))
    assert rein2(["study", "status", str(study), "--results", str(tmp_path)]) == 0
    assert "\tchanged\t" in capsys.readouterr().out
    assert rein2(["study", "rehash", str(study), "--results", str(tmp_path)]) == 0
    assert (
        f"rehashed {rows[0]['trial']} in {record.TABLE}: {'0' * 15}a -> {digest}" in capsys.readouterr().out
    )
    assert _rows(out)[0]["config_hash"] == digest and _rows(out)[0]["rehashed_from"] == "0" * 15 + "a"
    assert rein2(["study", "status", str(study), "--results", str(tmp_path)]) == 0
    assert capsys.readouterr().out.count("\tfinished\t") == 2


def test_a_factory_study_reruns_tiny_and_its_table_alone_rebuilds_both_reports(tmp_path: Path) -> None:
    study = _tiny(STUDIES / "factory_cartpole.yaml", tmp_path / "factory_cartpole.yaml")
    data = yaml.safe_load(study.read_text())
    data["trials"] = data["trials"][:1]
    study.write_text(yaml.safe_dump(data, sort_keys=False))
    assert _run(study, tmp_path) == 0
    out = tmp_path / "factory_cartpole"
    (row,) = _rows(out)
    leaves = sorted({k.split("/")[0] for k in row if k.endswith("/env_id")})
    assert len(leaves) >= 2, leaves
    for leaf in leaves:
        cols = read_columns(out / f"{row['trial']}.csv")
        assert float(row[f"{leaf}/curve_steps"]) == cols[f"{leaf}/inner_steps"][-1]
        assert row[f"{leaf}/S"] != "" and row[f"{leaf}/mean@S"] != ""
    reports = {name: (out / name).read_text() for name in ("report.md", "factory_report.md")}
    assert "| factory |" in reports["factory_report.md"] or "| factory/" in reports["factory_report.md"]
    _drop_trial_files(out)
    assert rein2(["study", "report", str(study), "--results", str(tmp_path)]) == 0
    for name, text in reports.items():
        assert (out / name).read_text() == text, name


def test_a_search_reruns_tiny_and_its_points_and_table_alone_rebuild_the_report(tmp_path: Path) -> None:
    pytest.importorskip("optuna")
    search = STUDIES.parent / "searches" / "tiny.yaml"
    argv = ["study", "tune", str(search), "--workers", "0", "--trials", "2", "--results", str(tmp_path)]
    assert rein2(argv) == 0
    out = tmp_path / "tune_tiny"
    points = (out / "points.jsonl").read_text().splitlines()
    assert len(points) == 2
    rows = _rows(out)
    assert rows and {r["trial"].rsplit("-", 1)[0] for r in rows} <= {
        "tiny_two_tier-t0000",
        "tiny_two_tier-t0001",
    }
    report = (out / "report.md").read_text()
    assert "Points: 2" in report
    shutil.rmtree(out / "points")
    for path in out.glob("optuna.journal*"):
        path.unlink()
    _drop_trial_files(out)
    assert rein2(["study", "tune", str(search), "--report", "--results", str(tmp_path)]) == 0
    assert (out / "report.md").read_text() == report
    assert rein2(argv) == 0  # the points and seed trials recorded: nothing is trained again
    assert len((out / "points.jsonl").read_text().splitlines()) == 2
    assert not list(out.glob("*.json")) and not [p for p in (out / "runs").iterdir() if p.is_dir()]


def test_a_committed_study_runs_nothing_and_says_how_to_rerun(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A copy of table1_cartpole.yaml beside a copy of its record: every trial finished, none run."""
    monkeypatch.chdir(ROOT)  # the study file names its configs relative to the checkout
    (tmp_path / "studies").mkdir()
    (tmp_path / "results" / "table1_cartpole").mkdir(parents=True)
    shutil.copy(
        ROOT / "benchmarks" / "results" / "table1_cartpole" / record.TABLE,
        tmp_path / "results" / "table1_cartpole",
    )
    study = tmp_path / "studies" / "table1_cartpole.yaml"
    shutil.copy(STUDIES / "table1_cartpole.yaml", study)
    capsys.readouterr()
    assert rein2(["study", "run", str(study), "--workers", "0"]) == 0
    said = capsys.readouterr().out
    table = tmp_path / "results" / "table1_cartpole" / record.TABLE
    n = len(_rows(table.parent))
    assert n > 30 and f"{n} trials already recorded in {table}; nothing to run (use --results DIR" in said
    committed = (ROOT / "benchmarks" / "results" / "table1_cartpole" / "report.md").read_text()
    assert (table.parent / "report.md").read_text() == committed
    assert not (tmp_path / "results" / "table1_cartpole" / "runs").exists()


def test_compact_without_trials_and_a_broken_table_are_one_line_and_write_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = _tiny(STUDIES / "table1_cartpole.yaml", tmp_path / "table1_cartpole.yaml")
    assert rein2(["study", "compact", str(study), "--results", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert "nothing to record" in err and "\n" not in err and not (tmp_path / "r").exists()
    (tmp_path / "r" / "table1_cartpole").mkdir(parents=True)
    bad = tmp_path / "r" / "table1_cartpole" / record.TABLE
    for text, why in [
        ("id,seed\nx,1\n", "no 'trial' column"),
        ("trial,snapshots,inner/env_id\nx,7,CartPole-v1\n", "not a trials.csv row"),
    ]:
        bad.write_text(text)
        assert rein2(["study", "status", str(study), "--results", str(tmp_path / "r")]) == 2
        err = capsys.readouterr().err.strip()
        assert why in err and "\n" not in err and bad.read_text() == text, err


def test_outputs_fold_keeps_every_line_and_unfold_writes_the_files_back(tmp_path: Path) -> None:
    """A script's folder: JSONs folded (models/ and runs/ skipped), then the files gone, folded again."""
    src = tmp_path / "race"
    for rel, data in {
        "a/x_seed1.json": {"steps": 1},
        "b.json": [1, 2],
        "models/m.json": {},
        "runs/r.json": {},
    }.items():
        (src / rel).parent.mkdir(parents=True, exist_ok=True)
        (src / rel).write_text(json.dumps(data))
    (src / "report.md").write_text("# race\n")
    path, n = outputs.fold(src)
    assert n == 2 and [json.loads(line)["file"] for line in path.read_text().splitlines()] == [
        "a/x_seed1.json",
        "b.json",
    ]
    (src / "a" / "x_seed1.json").unlink()
    (src / "b.json").write_text(json.dumps([3]))
    assert outputs.fold(src)[1] == 2 and outputs.read_outputs(src) == {
        "a/x_seed1.json": {"steps": 1},
        "b.json": [3],
    }
    assert outputs.unfold(src, tmp_path / "back") == 2
    assert json.loads((tmp_path / "back" / "a" / "x_seed1.json").read_text()) == {"steps": 1}
    assert (tmp_path / "back" / "report.md").read_text() == "# race\n"
    (src / outputs.OUTPUTS).write_text(json.dumps({"file": "../escape.json", "data": 1}) + "\n")
    with pytest.raises(ValueError, match="not a path below"):
        outputs.unfold(src, tmp_path / "bad")
    assert not (tmp_path / "bad").exists()
