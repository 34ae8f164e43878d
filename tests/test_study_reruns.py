"""Every committed study's and search's command (``rein2 study run`` / ``tune``) runs at this commit.

A committed result is only as good as the command that made it: one that no longer runs cannot be
checked or extended. Each bundled study file (``benchmarks/studies/*.yaml``, the transfer studies
aside: tests/test_study_transfer.py; and ``factory_cartpole_transfer``, which starts from the model
zips that ``factory_cartpole`` trains, not kept in the repository) is rerun in a tiny form, through
the CLI, into a temp results folder: the same name, keys and first variant of each trial group, on
its first seed, for :data:`TINY_META_STEPS` meta-steps with one snapshot. The run must finish every
trial and write its reports (``report.md``, and ``factory_report.md`` where the study asks for one).
Each bundled search (``benchmarks/searches/*.yaml``) likewise runs two points of its space through
``rein2 study tune``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import ROOT, bench_script

from rein2_tiers import cli
from rein2_tiers.study.transfer import is_transfer
from rein2_tiers.study.trials import project_root

TINY_META_STEPS = 4
NEEDS_TRAINED_TOPS = {"factory_cartpole_transfer"}  # starts from factory_cartpole's model zips, not kept
STUDIES = sorted(
    p
    for p in (ROOT / "benchmarks" / "studies").glob("*.yaml")
    if not is_transfer(p) and p.stem not in NEEDS_TRAINED_TOPS
)


def tiny_study(path: Path) -> dict[str, Any]:
    """The study of ``path`` in tiny form (see the module docstring); config paths made absolute, so
    the copy runs from any folder."""
    data = yaml.safe_load(path.read_text())
    root = project_root(path)
    groups = []
    for group in data["trials"]:
        variants = group.get("variants") or {"base": {}}
        first = next(iter(variants))
        groups.append(
            {
                **group,
                "config": str((root / group["config"]).resolve()),
                "seeds": group["seeds"][:1],
                "variants": {first: variants[first] or {}},
                "meta_steps": TINY_META_STEPS,
                "snapshots": [TINY_META_STEPS],
                "window": 2,
            }
        )
    data.pop("record", None)  # a rerun elsewhere has no committed folder of its own
    return {**data, "trials": groups}


@pytest.mark.slow
@pytest.mark.parametrize("study", STUDIES, ids=lambda p: p.stem)
def test_a_committed_study_reruns_in_tiny_form(
    study: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = tiny_study(study)
    tiny = tmp_path / study.name
    tiny.write_text(yaml.safe_dump(data, sort_keys=False))
    results = tmp_path / "results"
    code = cli.main(["study", "run", str(tiny), "--results", str(results), "--workers", "0"])
    assert code == 0, capsys.readouterr().err[-3000:]
    assert cli.main(["study", "status", str(tiny), "--results", str(results)]) == 0
    states = [line.split("\t")[1] for line in capsys.readouterr().out.splitlines() if "\t" in line]
    assert states and set(states) == {"finished"}, states
    out = results / data["name"]
    reports = ["report.md", *(["factory_report.md"] if data.get("factory_report") else [])]
    assert [r for r in reports if not (out / r).is_file()] == [], sorted(p.name for p in out.iterdir())


def test_the_tiny_form_keeps_each_groups_keys_and_shortens_it() -> None:
    """What the reruns check is the study's own structure: only seeds, variants and lengths shrink."""
    assert len(STUDIES) >= 20 and len(SEARCHES) >= 2  # the reruns are parametrized by these lists
    path = ROOT / "benchmarks" / "studies" / "factory_cartpole.yaml"
    original, tiny = yaml.safe_load(path.read_text()), tiny_study(path)
    assert tiny["name"] == original["name"] and tiny["factory_report"] is True
    for before, after in zip(original["trials"], tiny["trials"], strict=True):
        assert set(before) | {"variants", "meta_steps", "snapshots", "window"} == set(after)
        assert Path(after["config"]).is_file() and after["seeds"] == before["seeds"][:1]
        assert len(after["variants"]) == 1 and after["meta_steps"] == TINY_META_STEPS


SEARCHES = sorted((ROOT / "benchmarks" / "searches").glob("*.yaml"))
TINY_POINTS = 2


def tiny_search(path: Path) -> dict[str, Any]:
    """The search of ``path`` in tiny form: its study part as :func:`tiny_study`, its objective at
    the one snapshot, :data:`TINY_POINTS` points, random ones (the sampler's startup) included."""
    data = tiny_study(path)
    search = dict(data["search"], n_trials=TINY_POINTS)
    if "objective" in search and "snapshot" in search["objective"]:
        search["objective"] = {**search["objective"], "snapshot": TINY_META_STEPS}
    if "sampler" in search:
        search["sampler"] = {**search["sampler"], "n_startup_trials": 1}
    return {**data, "search": search}


@pytest.mark.slow
@pytest.mark.parametrize("search", SEARCHES, ids=lambda p: p.stem)
def test_a_committed_search_reruns_in_tiny_form(
    search: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``rein2 study tune SEARCH`` of each bundled search, in tiny form: every point finishes (or is
    pruned) and the report is written."""
    pytest.importorskip("optuna")
    data = tiny_search(search)
    tiny = tmp_path / search.name
    tiny.write_text(yaml.safe_dump(data, sort_keys=False))
    results = tmp_path / "results"
    code = cli.main(["study", "tune", str(tiny), "--results", str(results), "--workers", "0"])
    assert code == 0, capsys.readouterr().err[-3000:]
    out = results / data["name"]
    points = [json.loads(p.read_text()) for p in sorted((out / "points").glob("t*.json"))]
    assert [p["state"] in ("complete", "pruned") for p in points] == [True] * TINY_POINTS, points
    assert (out / "report.md").is_file()


# --- the exploration trials (benchmarks/exploration.py run), from before rein2 study existed ------

EXPLORATION = ROOT / "benchmarks" / "results" / "exploration"


def exploration_records() -> list[dict[str, Any]]:
    """One committed exploration record per distinct (config, overrides), from its JSON files (or
    their fold, ``outputs.jsonl``: one ``{"file", "data"}`` line per file)."""
    folded = EXPLORATION / "outputs.jsonl"
    if folded.is_file():
        records = [json.loads(line)["data"] for line in folded.read_text().splitlines() if line.strip()]
    else:
        records = [json.loads(p.read_text()) for p in sorted(EXPLORATION.glob("*.json"))]
    distinct = {(r["config"], json.dumps(r["overrides"], sort_keys=True)): r for r in records}
    return sorted(distinct.values(), key=lambda r: (r["name"], r["seed"]))


def test_the_exploration_records_are_read() -> None:
    """The reruns below are parametrized by the records: none found would silently run none."""
    records = exploration_records()
    assert len(records) >= 30 and all({"config", "seed", "overrides", "name"} <= set(r) for r in records)


def one_per_config() -> list[dict[str, Any]]:
    """The first record of each config: the reruns check the command path, not every override."""
    first: dict[str, dict[str, Any]] = {}
    for record in exploration_records():
        first.setdefault(record["config"], record)
    return list(first.values())


@pytest.mark.slow
@pytest.mark.parametrize("record", one_per_config(), ids=lambda r: r["name"])
def test_a_committed_exploration_trial_reruns_in_tiny_form(record: dict[str, Any], tmp_path: Path) -> None:
    """Its command (config, seed and overrides as recorded) for 4 meta-steps: no error, a snapshot."""
    sets = [f"{key}={json.dumps(value)}" for key, value in record["overrides"].items()]
    argv = [str(ROOT / record["config"]), "--seed", str(record["seed"]), "--name", record["name"]]
    argv += ["--steps", str(TINY_META_STEPS), "--snapshots", str(TINY_META_STEPS), "--out", str(tmp_path)]
    bench_script("exploration").main(["run", *argv, "--set", *sets] if sets else ["run", *argv])
    rerun = json.loads((tmp_path / f"{record['name']}-s{record['seed']}.json").read_text())
    assert rerun["error"] is None and str(TINY_META_STEPS) in rerun["snapshots"], rerun
    assert rerun["overrides"] == record["overrides"]
