"""A meta-learner whose update blows up stops with one clear DivergenceError, not a torch traceback."""

from __future__ import annotations

import pytest
from conftest import tiny_dict

from rein2_tiers.config import parse_config
from rein2_tiers.errors import DivergenceError, Rein2Error
from rein2_tiers.run import train


def test_huge_learning_rate_on_many_action_dimensions_is_one_clear_error(tmp_path) -> None:
    data = tiny_dict()
    meta = data["hierarchy"]["nodes"][0]
    meta["learner"]["kwargs"].update({"learning_rate": 5.0, "n_epochs": 10})
    meta["outer"]["observation"] = "zeros"
    data["hierarchy"]["edges"][0]["strategy"] = {"name": "random", "fraction": 1.0}
    with pytest.raises(DivergenceError, match=r"meta-learner 'meta' diverged.*k = 114") as info:
        train(parse_config(data), out_dir=tmp_path)
    assert isinstance(info.value, Rein2Error)
    assert not (tmp_path / "tiny" / "result.json").exists()  # a diverged run is not a finished one


def _wide(**learner) -> dict:
    """CartPole DQN [256, 256] with the paper's 1 % subset: k = 676 action dimensions."""
    data = tiny_dict()
    meta = data["hierarchy"]["nodes"][0]
    meta["learner"]["kwargs"].update({"n_steps": 16, "batch_size": 16, "n_epochs": 10})
    meta["learner"]["net_arch"] = [64, 64]
    meta["learner"].update(learner)
    data["hierarchy"]["nodes"][1]["learner"]["net_arch"] = [256, 256]
    data["hierarchy"]["edges"][0]["strategy"] = {"name": "random", "fraction": 0.01}
    return data


@pytest.mark.slow
def test_learning_rate_times_k_trains_large_action_spaces(tmp_path) -> None:
    result = train(parse_config(_wide(learning_rate_times_k=0.14)), out_dir=tmp_path)
    assert result.meta_steps == 16  # one PPO update of 16 samples, ten epochs
    from stable_baselines3 import PPO

    meta = PPO.load(result.run_dir / "models" / "meta.zip")
    assert meta.learning_rate == pytest.approx(0.14 / 676)


def test_learning_rate_given_twice_is_a_config_error() -> None:
    data = _wide(learning_rate_times_k=0.14)
    data["hierarchy"]["nodes"][0]["learner"]["kwargs"]["learning_rate"] = 1e-3
    with pytest.raises(Rein2Error, match=r"learning_rate_times_k or kwargs\.learning_rate"):
        parse_config(data)
