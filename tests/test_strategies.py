"""Weight-subset strategies: sizes, determinism, coverage, plugins."""

from __future__ import annotations

import numpy as np
import pytest

from rein2_tiers import registry
from rein2_tiers.config import StrategyConfig
from rein2_tiers.strategies import LayerwiseSubset, make_strategy, subset_size

SIZES = [256, 64, 4096, 64, 128, 2]  # DQN [64, 64] on CartPole: 4 610 weights


def test_subset_size_rules() -> None:
    assert subset_size(4610, 0.01, None) == 46
    assert subset_size(4610, StrategyConfig().fraction, None) == 46  # the paper's default 1 %, in the schema
    assert subset_size(4610, None, 7) == 7
    assert subset_size(10, 0.01, None) == 1
    with pytest.raises(ValueError, match="exceeds"):
        subset_size(10, None, 11)


@pytest.mark.parametrize("name", ["random", "layerwise", "output_first"])
def test_strategies_are_seeded_unique_and_in_range(name: str) -> None:
    pick = make_strategy(name).select(SIZES, 46, np.random.default_rng(3))
    again = make_strategy(name).select(SIZES, 46, np.random.default_rng(3))
    other = make_strategy(name).select(SIZES, 46, np.random.default_rng(4))
    np.testing.assert_array_equal(pick, again)
    assert not np.array_equal(pick, other)
    assert pick.size == 46 and np.unique(pick).size == 46
    assert pick.min() >= 0 and pick.max() < sum(SIZES)


def test_layerwise_touches_every_tensor() -> None:
    pick = LayerwiseSubset().select(SIZES, 46, np.random.default_rng(0))
    bounds = np.cumsum([0, *SIZES])
    counts = np.histogram(pick, bins=bounds)[0]
    assert (counts >= 1).all() and counts.sum() == 46


def test_output_first_starts_at_the_output() -> None:
    pick = make_strategy("output_first").select(SIZES, 100, np.random.default_rng(0))
    assert pick.min() >= sum(SIZES) - 130  # the output bias (2) and weight (128) come first


def test_full_is_everything() -> None:
    assert make_strategy("full").select(SIZES, 1, np.random.default_rng(0)).size == sum(SIZES)


def test_plugin_strategy_registers_by_name() -> None:
    class FirstK:
        def select(self, layer_sizes, k, rng):
            return np.arange(k)

    registry.register("strategy", "first_k", FirstK)
    try:
        np.testing.assert_array_equal(
            make_strategy("first_k").select(SIZES, 3, np.random.default_rng()), [0, 1, 2]
        )
    finally:
        registry._TABLES["strategy"].pop("first_k")
    with pytest.raises(KeyError, match="known: full, layerwise"):
        make_strategy("first_k")
