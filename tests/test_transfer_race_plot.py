"""The race picture reads the committed race as the paired table does: the same counts, drawn."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
from conftest import ROOT, bench_script

from rein2_tiers.experiments.paired import PairedArgs, run_paired
from rein2_tiers.study.outputs import unfold

plot = bench_script("transfer_race_plot")
CUT = "k200_sm0.5_scr2_b20000_fb_cut"


@pytest.fixture(scope="module")
def acrobot(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The committed Acrobot transfer folder, its outputs.jsonl written back as the scripts' files."""
    dest = tmp_path_factory.mktemp("transfer_acrobot_heldout")
    assert unfold(ROOT / "benchmarks" / "results" / "transfer_acrobot_heldout", dest) > 600
    return dest


def test_the_curves_count_what_the_paired_table_counts(acrobot: Path) -> None:
    factory, base, budget, _ = plot.load(acrobot / "race", acrobot / "race_adapt", acrobot / "baselines", CUT)
    steps = plot.contestants(factory, base)
    assert next(iter(steps)) == "probe_top_adapt" and "drppo_ft" in steps and "dqn:charged" not in steps
    grid = np.array([10.0, 2_000.0, float(budget)])
    lead = plot.solved_share(steps["probe_top_adapt"], grid) * 48
    assert np.allclose(lead, [30, 39, 40])  # paired.md: 39/48 within 2 000, 40/48 within 20 000
    assert np.allclose(plot.solved_share(steps["drppo_zero"], grid) * 48, [14, 14, 14])
    assert np.allclose(plot.solved_share(steps["ars"], grid) * 48, [0, 0, 2])


def test_it_draws_the_acrobot_race(tmp_path: Path, acrobot: Path) -> None:
    out = tmp_path / "race.png"
    plot.main(["--held", str(acrobot), "--adapt-tag", CUT, "--out", str(out)])
    image = matplotlib.image.imread(out)
    assert image.shape[0] > 300 and image.shape[1] > 800


def test_the_paired_table_pairs_any_lead_with_the_baselines(tmp_path: Path, acrobot: Path) -> None:
    """``lead: descriptor_top_adapt``: the descriptor top's adaptation folder, paired and named as such."""
    out = tmp_path / "paired.md"
    descriptor = acrobot / "race_adapt_descriptor"
    args = PairedArgs(held=acrobot, adapt=descriptor, adapt_tag=CUT, tops=acrobot / "descriptor", out=out)
    assert run_paired(args.model_copy(update={"lead": "descriptor_top_adapt"})) == out
    text = out.read_text()
    assert "| descriptor_top_adapt | charged | 48 | 27/48 | 31/48 |" in text
    assert "descriptor_top_adapt confirmed a solver within 2,000 on 27" in text
    assert "| probe_top_adapt | charged | 48 | 35/48 |" in text  # the race's own, uncut adaptation
