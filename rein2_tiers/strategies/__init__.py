"""Weight-subset strategies: which of a child's weights its parent writes."""

from rein2_tiers.strategies.subsets import (
    EdgeSubset,
    FullSubset,
    LayerwiseSubset,
    OutputFirstSubset,
    RandomSubset,
    WeightSubset,
    edge_subsets,
    input_scales,
    make_strategy,
    strategy_size,
    subset_size,
)

__all__ = [
    "EdgeSubset",
    "FullSubset",
    "LayerwiseSubset",
    "OutputFirstSubset",
    "RandomSubset",
    "WeightSubset",
    "edge_subsets",
    "input_scales",
    "make_strategy",
    "strategy_size",
    "subset_size",
]
