"""learner.learning_rate_decay_to: the meta-learner's learning rate falls linearly over the run."""

from __future__ import annotations

import csv

import pytest
from conftest import tiny_dict

from rein2_tiers.config import parse_config
from rein2_tiers.errors import Rein2Error
from rein2_tiers.run import train


def _decaying(fraction: float, **kwargs: object) -> dict:
    data = tiny_dict()
    meta = data["hierarchy"]["nodes"][0]
    meta["learner"]["kwargs"].update({"learning_rate": 1e-3, **kwargs})
    meta["learner"]["learning_rate_decay_to"] = fraction
    data["train"]["meta_steps"] = 32
    return data


def test_the_learning_rate_falls_to_its_fraction_by_the_last_meta_step(tmp_path) -> None:
    result = train(parse_config(_decaying(0.1)), out_dir=tmp_path)
    with (result.run_dir / "sb3" / "meta" / "progress.csv").open() as f:
        rates = [float(r["train/learning_rate"]) for r in csv.DictReader(f) if r.get("train/learning_rate")]
    assert len(rates) == 4  # one PPO update per 8 meta-steps
    assert rates == sorted(rates, reverse=True) and rates[0] < 1e-3
    # SB3 sets the rate of each update from the meta-steps done: 8/32 ... 32/32 of the way down
    assert rates == pytest.approx([1e-3 * (1 - 0.9 * done / 32) for done in (8, 16, 24, 32)], rel=1e-6)
    from stable_baselines3 import PPO

    model = PPO.load(result.run_dir / "models" / "meta.zip")
    assert model.lr_schedule(0.0) == pytest.approx(1e-4)  # the schedule travels in the zip


def test_a_constant_rate_is_the_default(tmp_path) -> None:
    data = _decaying(0.1)
    del data["hierarchy"]["nodes"][0]["learner"]["learning_rate_decay_to"]
    result = train(parse_config(data), out_dir=tmp_path)
    with (result.run_dir / "sb3" / "meta" / "progress.csv").open() as f:
        rates = {float(r["train/learning_rate"]) for r in csv.DictReader(f) if r.get("train/learning_rate")}
    assert rates == {1e-3}


def test_a_decay_without_a_rate_to_decay_is_a_config_error() -> None:
    data = _decaying(0.5)
    del data["hierarchy"]["nodes"][0]["learner"]["kwargs"]["learning_rate"]
    with pytest.raises(Rein2Error, match=r"learning_rate_decay_to decays a learning rate given here"):
        parse_config(data)


def test_a_decay_on_a_leaf_or_in_a_factory_is_a_config_error() -> None:
    data = tiny_dict()
    leaf = data["hierarchy"]["nodes"][1]["learner"]
    leaf.update(learning_rate_decay_to=0.5, kwargs={"learning_rate": 1e-3})
    with pytest.raises(Rein2Error, match=r"on leaf 'inner': leaves are written, not trained"):
        parse_config(data)
    from rein2_tiers.config import load_config

    three = load_config("configs/tiny_three_tier.yaml").model_dump()
    top = next(n for n in three["hierarchy"]["nodes"] if n["env"] is None)
    top["learner"]["learning_rate_decay_to"] = 0.5
    top["learner"]["kwargs"]["learning_rate"] = 1e-3
    top["learner"]["learning_rate_times_k"] = None
    with pytest.raises(Rein2Error, match=r"meta-learners learns in blocks"):
        parse_config(three)
