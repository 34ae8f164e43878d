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
