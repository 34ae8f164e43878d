"""A third tier over family tops (``three-tier-families``): it trains on the middles' training members,
writes its offsets into the middles' output biases, and races the held-out members under both."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from rein2_tiers.errors import Rein2Error
from rein2_tiers.evaluation import make_backend
from rein2_tiers.experiments.three_tier import (
    Middle,
    ThreeTierArgs,
    ThreeTierReportArgs,
    _Family,
    run_three_tier,
    run_three_tier_report,
)
from rein2_tiers.experiments.tops import TopsArgs, run_tops

CONFIG = ROOT / "configs" / "transfer" / "mountaincar_conditioned_probe.yaml"
ADAPT = {"candidates": 2, "sigma_mult": 0.5, "screen_episodes": 1, "fallback": False, "cut": True}


@pytest.fixture(scope="module")
def middles(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A tiny MountainCar-family probe top (one rollout of its 11 training members) for seed 3."""
    out = tmp_path_factory.mktemp("tops")
    run_tops(TopsArgs(config=CONFIG, seeds=[3], meta_steps=44, variant="probe", out=out))
    return out / "probe"


def _args(middles: Path, out: Path, **kw: object) -> ThreeTierArgs:
    data = {"middles": [{"config": CONFIG, "tops": middles, "adapt": ADAPT}], "seed": 3, "budget": 300}
    return ThreeTierArgs.model_validate({**data, "episodes": 1, "out": out, **kw})


def test_an_offset_lands_in_the_middle_s_output_bias(middles: Path) -> None:
    backend = make_backend("vector")
    family = _Family(Middle(config=CONFIG, tops=middles), 3, backend)
    _env, mean = family.members[0]
    obs = np.zeros((1, *family.model.observation_space.shape), np.float32)
    before, _ = family.model.predict(obs, deterministic=True)
    offset = 0.01 * np.arange(family.size)
    after, _ = family.shifted(offset).predict(obs, deterministic=True)
    assert np.allclose(after - before, offset, atol=1e-6)  # inside the action bound: no clipping here
    assert family.size == mean.size == 9  # a linear Q-net on MountainCar: 2 x 3 weights and 3 biases
    backend.close()


def test_an_untrained_top_changes_nothing_and_a_trained_one_is_charged(middles: Path, tmp_path: Path) -> None:
    run_three_tier(_args(middles, tmp_path, top_steps=0, variant="untrained"))
    untrained = json.loads((tmp_path / "untrained" / "seed3.json").read_text())
    (fam,) = untrained["families"].values()
    assert not any(fam["offset"]) and untrained["top_inner_steps"] == 0
    assert fam["three_tier"] == fam["two_tier"] and len(fam["two_tier"]) == 7  # the 7 held-out members
    run_three_tier(_args(middles, tmp_path, top_steps=8, n_steps=4, variant="trained"))
    trained = json.loads((tmp_path / "trained" / "seed3.json").read_text())
    (fam,) = trained["families"].values()
    assert len(trained["top_rewards"]) == 8 and len(fam["offset"]) == 9
    assert trained["top_inner_steps"] >= 8 * 11 * 1 * 2  # 8 writes x 11 training members x 1 episode
    assert fam["two_tier"] == untrained["families"]["MountainCarFamily-v0"]["two_tier"]  # the same middle
    run_three_tier_report(ThreeTierReportArgs(root=tmp_path, variants=["untrained", "trained"]))
    report = (tmp_path / "three_tier_report.md").read_text()
    assert "## untrained" in report and "## trained" in report and report.count("| 3 | ") == 2
    untrained_part = report.split("## trained")[0]  # untrained: nothing moved
    assert "Three minus two, per seed: +0.00 pairs [+0.00, +0.00]" in untrained_part
    assert "three tiers faster on 0 pairs, slower on 0" in untrained_part


def test_a_missing_middle_is_named(tmp_path: Path) -> None:
    with pytest.raises(Rein2Error, match=r"no trained middle at .*seed3\.zip"):
        run_three_tier(_args(tmp_path / "none", tmp_path))
