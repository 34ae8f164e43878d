"""The transfer kind of study file: a real script trial runs, is skipped when finished, reports."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import ROOT

from rein2_tiers.cli import main as rein2
from rein2_tiers.errors import ConfigError
from rein2_tiers.study import api
from rein2_tiers.study.outputs import OUTPUTS, unfold
from rein2_tiers.study.transfer import is_transfer

STUDY = """\
kind: transfer
name: tiny_baseline
results: tiny/baselines
command: [benchmarks/transfer_baselines.py, --member, "{member}", --algos, drppo_zero,
          --seeds, "{seed}", --budget, "{budget}", --out, "{results}"]
variants: {b20000: {budget: "20000"}}
axes: {member: [mirror], seed: [10]}
outputs: ["{member}/drppo_zero_seed{seed}.json"]
expect: {budget: EXPECT}
fields: {zero-shot score: confirmations.0.score_100}
"""


def _study(tmp_path: Path, expect: int = 20000) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(STUDY.replace("EXPECT", str(expect)))
    return path


def test_a_transfer_study_runs_its_script_skips_it_when_finished_and_reports(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """DR-PPO zero-shot on one held-out member, the real script in this process (--workers 0)."""
    monkeypatch.chdir(ROOT)  # the study file is outside a checkout: its scripts are the cwd's
    path, results = _study(tmp_path), str(tmp_path / "results")
    result = tmp_path / "results" / "tiny" / "baselines" / "mirror" / "drppo_zero_seed10.json"
    assert api.study_status(path, results)[0][:2] == ("mirror-s10", "new")
    _, outcome = api.run_study(path, workers=0, results=results, log=lambda _: None)
    assert outcome == {"mirror-s10": "ok"} and result.is_file()
    stamp = result.stat().st_mtime_ns
    assert rein2(["study", "run", str(path), "--results", results]) == 0  # finished: skipped, not rerun
    assert "1 not run, 0 to run" in capsys.readouterr().out
    assert result.stat().st_mtime_ns == stamp
    assert rein2(["study", "status", str(path), "--results", results]) == 0
    assert capsys.readouterr().out.startswith("mirror-s10\tfinished\t--member mirror --algos drppo_zero")
    report = (result.parents[1] / "study.md").read_text()
    row = next(line for line in report.splitlines() if line.startswith("| mirror-s10 "))
    assert row.split(" | ")[1:4] == ["mirror", "10", "finished"]
    assert float(row.rstrip(" |").split(" | ")[-1].replace(",", "")) < 475  # DR-PPO fails the mirror
    # a result of another setting is "changed": named, never overwritten, not rerun
    changed = _study(tmp_path, expect=50000)
    assert api.study_status(changed, results)[0][1] == "changed"
    assert api.run_study(changed, results=results, log=lambda _: None)[1] == {"mirror-s10": "changed"}
    assert result.stat().st_mtime_ns == stamp


def test_a_transfer_trial_runs_as_its_own_process(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The default: one interpreter per trial (here the paired table of the committed race, numpy only)."""
    monkeypatch.chdir(ROOT)
    path = tmp_path / "paired.yaml"
    path.write_text(
        "kind: transfer\nname: paired\nresults: paired\naxes: {seed: [10]}\noutputs: [paired.md]\n"
        "command: [benchmarks/transfer_paired.py, --out, '{results}/paired.md']\n"
    )
    assert api.run_study(path, results=str(tmp_path), log=lambda _: None)[1] == {"s10": "ok"}
    assert "| probe_top_adapt | charged | 48 | 44/48 |" in (tmp_path / "paired" / "paired.md").read_text()
    assert api.study_status(path, str(tmp_path))[0][1] == "finished"


def test_the_bundled_transfer_studies_see_their_committed_results_as_finished(tmp_path: Path) -> None:
    """Their committed outputs (each results folder's outputs.jsonl, written back) count as finished."""
    bundled = sorted(p for p in (ROOT / "benchmarks" / "studies").glob("transfer_*.yaml") if is_transfer(p))
    assert len(bundled) >= 6
    for folded in (ROOT / "benchmarks" / "results").glob(f"*/{OUTPUTS}"):
        unfold(folded.parent, tmp_path / folded.parent.name)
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
        api.open_study(_study(tmp_path))  # plot / rehash have no meaning for script trials
    bad.write_text(STUDY.replace("EXPECT", "1").replace("axes:", "axis:"))
    with pytest.raises(ConfigError, match="axis: unknown key"):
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
        assert is_transfer(path) and len(api.study_status(path, tmp_path)) == 8, (
            text
        )  # 2 x 2 x 2 trials, none run
