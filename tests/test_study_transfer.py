"""The transfer kind of study file: a registered function per trial; each one run tiny from its study file."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import ROOT

from rein2_tiers.cli import main as rein2
from rein2_tiers.errors import ConfigError
from rein2_tiers.study import api
from rein2_tiers.study.outputs import restore_missing
from rein2_tiers.study.transfer import build_function_trials, is_transfer, load_transfer_study

STUDIES = ROOT / "benchmarks" / "studies"
STUDY = """\
kind: transfer
name: tiny_baseline
results: tiny/baselines
run: race
args: {env: "{member}", contestants: [a2c], seeds: ["{seed}"], budget: "{budget}", every: 300,
       out: "{results}"}
variants: {b300: {budget: "300"}}
axes: {member: [mirror], seed: [10]}
outputs: ["{member}/a2c_seed{seed}.json"]
expect: {budget: EXPECT}
fields: {own steps: env_steps_used}
"""


def _study(tmp_path: Path, expect: int = 300) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(STUDY.replace("EXPECT", str(expect)))
    return path


def test_a_transfer_study_calls_its_function_skips_it_when_finished_and_reports(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A2C for 300 env steps on one held-out member, through the registered ``race`` function."""
    monkeypatch.chdir(ROOT)  # the study file is outside a checkout: its relative paths are the cwd's
    path, results = _study(tmp_path), str(tmp_path / "results")
    result = tmp_path / "results" / "tiny" / "baselines" / "mirror" / "a2c_seed10.json"
    assert api.study_status(path, results)[0][:2] == ("mirror-s10", "new")
    _, outcome = api.run_study(path, workers=0, results=results, log=lambda _: None)
    assert outcome == {"mirror-s10": "ok"} and result.is_file()
    stamp = result.stat().st_mtime_ns
    assert rein2(["study", "run", str(path), "--results", results]) == 0  # finished: skipped, not rerun
    assert "1 not run, 0 to run" in capsys.readouterr().out
    assert result.stat().st_mtime_ns == stamp
    assert rein2(["study", "status", str(path), "--results", results]) == 0
    assert capsys.readouterr().out.startswith("mirror-s10\tfinished\tenv=['mirror'] contestants=['a2c']")
    report = (result.parents[1] / "study.md").read_text()
    row = next(line for line in report.splitlines() if line.startswith("| mirror-s10 "))
    assert row.split(" | ")[1:4] == ["mirror", "10", "finished"]
    assert float(row.rstrip(" |").split(" | ")[-1].replace(",", "")) >= 300  # its own env steps
    # a result of another setting is "changed": named, never overwritten, not rerun
    changed = _study(tmp_path, expect=500)
    assert api.study_status(changed, results)[0][1] == "changed"
    assert api.run_study(changed, results=results, log=lambda _: None)[1] == {"mirror-s10": "changed"}
    assert result.stat().st_mtime_ns == stamp


def _tiny(tmp_path: Path, name: str, args: dict[str, Any], axes: dict[str, list[Any]], **keys: Any) -> Path:
    """The bundled study ``name`` with smaller arguments and one value per axis, written to ``tmp_path``."""
    data = yaml.safe_load((STUDIES / f"{name}.yaml").read_text())
    data["args"].update(args)
    data["axes"] = axes
    data.update(keys)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _run(path: Path, results: Path, only: list[str] | None = None) -> dict[str, str]:
    return api.run_study(path, results=str(results), only=only, log=lambda _: None)[1]


def test_the_race_function_from_the_baselines_study(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    axes = {"algo": ["a2c"], "seed": [10], "member": ["acro-mirror"]}
    path = _tiny(tmp_path, "transfer_acrobot_baselines", {"budget": 200, "every": 200}, axes, report=None)
    path.write_text(
        path.read_text().replace("budget: 20000", "budget: 200").replace("every: 500", "every: 200")
    )
    assert _run(path, tmp_path) == {"a2c-s10-acro-mirror": "ok"}
    r = json.loads((tmp_path / "transfer_acrobot_heldout/baselines/acro-mirror/a2c_seed10.json").read_text())
    assert r["env_id"] == "AcrobotFamily-v0" and r["budget"] == 200 and r["env_steps_used"] >= 200


def test_the_tops_and_report_functions_from_the_tops_study(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(ROOT)
    path = _tiny(
        tmp_path, "transfer_heldout_tops", {"meta_steps": 12}, {"seed": [3]}, expect={"meta_steps": 12}
    )
    assert _run(path, tmp_path, only=["probe-s3"]) == {"probe-s3": "ok"}
    top = json.loads((tmp_path / "transfer_heldout" / "probe" / "seed3.json").read_text())
    assert top["meta_steps"] == 12 and top["held_out_n"] == 8 and top["pretrain_inner_steps"] > 0
    assert (tmp_path / "transfer_heldout" / "probe" / "models" / "seed3.zip").is_file()


@pytest.fixture(scope="module")
def tiny_tops(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A transfer-tops folder with a 12-meta-step probe top of seed 10 (``probe/models/seed10.zip``)."""
    from rein2_tiers.experiments.tops import TopsArgs, run_tops

    out = tmp_path_factory.mktemp("tops")
    probe = ROOT / "configs" / "transfer" / "factory_conditioned_probe.yaml"
    run_tops(TopsArgs(config=probe, seeds=[10], meta_steps=12, variant="probe", out=out))
    return out


def test_the_adapt_and_paired_functions_from_the_adapt_study(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, tiny_tops: Path
) -> None:
    """A tiny probe top of seed 10 adapts to one member; the report pairs the committed race."""
    monkeypatch.chdir(ROOT)
    held = tmp_path / "transfer_heldout"  # the committed outputs, written back as files
    restore_missing(ROOT / "benchmarks" / "results" / "transfer_heldout", held)
    report = {"run": "transfer-paired", "args": {"held": str(held), "out": str(tmp_path / "paired.md")}}
    axes = {"seed": [10], "member": ["mirror"]}
    path = _tiny(
        tmp_path, "transfer_heldout_adapt", {"budget": 300}, axes, report=report, expect={"budget": 300}
    )
    path.write_text(
        path.read_text().replace("benchmarks/results/transfer_heldout/probe", str(tiny_tops / "probe"))
    )
    path.write_text(path.read_text().replace("_b20000_fb", "_b300_fb"))  # the setting's folder
    assert _run(path, tmp_path, only=["probe-"]) == {"probe-s10-mirror": "ok"}
    race = json.loads(
        (tmp_path / "transfer_heldout/race_adapt/k200_sm1_scr2_b300_fb/mirror_seed10.json").read_text()
    )
    assert (
        race["budget"] == 300
        and race["adapt"]["candidates"] == 200
        and race["how"] in ("zero-shot", "candidate", "continued", "none")
    )
    assert "| probe_top_adapt | charged | 48 | 44/48 |" in (tmp_path / "paired.md").read_text()


@pytest.mark.slow
def test_the_new_task_race_function_from_the_race_study(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, tiny_tops: Path
) -> None:
    monkeypatch.chdir(ROOT)
    args = {"budget": 100, "tops": str(tiny_tops), "descriptor_config": None}
    path = _tiny(tmp_path, "transfer_heldout_race", args, {"seed": [10]}, expect={"budget": 100}, report=None)
    assert _run(path, tmp_path) == {"s10": "ok"}
    race = json.loads((tmp_path / "transfer_heldout" / "race" / "mirror_seed10.json").read_text())
    assert race["budget"] == 100 and {"probe_top", "untrained_top", "two_tier"} <= set(race["results"])


def test_the_cross_seed_study_checks_its_arguments(tmp_path: Path) -> None:
    """Its trials' arguments are the ``cross-seed`` function's model (every variant's config a path)."""
    trials = api.study_status(STUDIES / "transfer_cross_seed.yaml", tmp_path)
    assert len(trials) == 6 and {t[2].split(" train_seeds=")[1][:3] for t in trials} == {"[0]", "[1]", "[2]"}
    assert any("meta_steps=1000" in t[2] and "cartpole_ppo_dqn_best.yaml" in t[2] for t in trials)


def test_the_bundled_transfer_studies_see_their_committed_results_as_finished(tmp_path: Path) -> None:
    """Their committed outputs (each record's outputs.jsonl) count as finished in any results folder."""
    bundled = sorted(p for p in STUDIES.glob("transfer_*.yaml") if is_transfer(p))
    assert len(bundled) == 29
    for path in bundled:
        states = [state for _, state, _ in api.study_status(path, tmp_path)]
        assert states and "changed" not in states, path
        if path.stem in ("transfer_heldout_race", "transfer_heldout_adapt"):
            assert set(states) == {"finished"}, path  # rerunning them retrains nothing committed
        if path.stem == "transfer_heldout_tops":  # its JSONs are committed, its model zips are not
            assert set(states) == {"partial"}, path


def test_a_bad_transfer_study_is_one_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(STUDY.replace("EXPECT", "1").replace('"{seed}"', '"{sede}"'))
    with pytest.raises(ConfigError, match=r"\{sede\} is not an axis"):
        api.study_status(bad)
    with pytest.raises(ConfigError, match="no Ray"):
        api.run_study(_study(tmp_path), ray=True)
    with pytest.raises(ConfigError, match="run, status and report only"):
        api.open_study(_study(tmp_path))  # plot / rehash have no meaning for function trials
    bad.write_text(STUDY.replace("EXPECT", "1").replace("axes:", "axis:"))
    with pytest.raises(ConfigError, match="axis: unknown key"):
        api.study_status(bad)
    bad.write_text(STUDY.replace("EXPECT", "1").replace("run: race", "run: scripts/my_race.py"))
    with pytest.raises(ConfigError, match="no study function; known: cross-seed"):
        api.study_status(bad)
    bad.write_text(STUDY.replace("EXPECT", "1").replace('budget: "{budget}"', "budget: -5"))
    with pytest.raises(ConfigError, match=r"args\.budget: Input should be greater than 0"):
        api.study_status(bad)
    bad.write_text(STUDY.replace("EXPECT", "1").replace("out:", "output:"))
    with pytest.raises(ConfigError, match=r"args\.output: Extra inputs are not permitted"):
        api.study_status(bad)


def test_the_documented_transfer_study_files_are_valid(tmp_path: Path) -> None:
    """docs/guide/studies.md's example and the module docstring's build their trials."""
    from rein2_tiers.study import transfer

    blocks = [
        b.split("```", 1)[0]
        for b in (ROOT / "docs" / "guide" / "studies.md").read_text().split("```yaml\n")[1:]
    ]
    texts = [b for b in blocks if "kind: transfer" in b]
    texts.append(
        "\n".join(x[4:] for x in (transfer.__doc__ or "").split("::\n\n")[1].split("\n\n")[0].splitlines())
    )
    for i, text in enumerate(texts):
        path = tmp_path / f"doc{i}.yaml"
        path.write_text(text)
        assert is_transfer(path) and len(api.study_status(path, tmp_path)) == 8, text  # 2 x 2 x 2, none run


def test_the_acrobot_tops_report_builds_without_a_descriptor_top_in_its_race(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Its race raced the probe top only: the descriptor top's break-even line is left out, not a crash."""
    record = tmp_path / "record"
    shutil.copytree(ROOT / "benchmarks" / "results" / "transfer_acrobot_heldout", record)
    api.report_study(STUDIES / "transfer_acrobot_tops.yaml", record)
    printed = capsys.readouterr().out
    assert "probe_top: pre-training" in printed and "descriptor_top: pre-training" not in printed


def test_the_cross_seed_writer_function_from_its_study(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(ROOT)
    args = {"meta_steps": 8, "test_seeds": [800, 801]}
    path = _tiny(tmp_path, "transfer_cross_seed_writer", args, {"fraction": [0.05], "top_seed": [0]})
    assert _run(path, tmp_path) == {"0.05-0": "ok"}
    result = json.loads((tmp_path / "cross_seed" / "writer" / "fraction0.05_top0.json").read_text())
    assert result["meta_steps"] == 8 and result["train_seeds"] == [0, 1, 2] and len(result["rows"]) == 2
    assert [row["transplant_from"] for row in result["rows"]] == [801, 800]


def test_relative_paths_inside_lists_and_nested_args_are_the_checkout_s(tmp_path: Path) -> None:
    """The three-tier study names its middles' configs in a list of nested entries: each is resolved
    against the checkout, not the cwd, as a top-level path is."""
    study = load_transfer_study(STUDIES / "transfer_three_tier_tune.yaml")
    (first, *_) = build_function_trials(study, tmp_path / "out", ROOT)
    configs = [m.config for m in first.args.middles]  # type: ignore[attr-defined]
    assert configs and all(c.is_absolute() and c.is_file() for c in configs)
    assert all(str(m.tops).startswith(str(tmp_path)) for m in first.args.middles)  # type: ignore[attr-defined]
