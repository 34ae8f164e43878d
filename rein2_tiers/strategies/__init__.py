"""Weight-subset strategies: which of a child's weights its parent writes."""

from rein2_tiers.strategies.subsets import (
    FullSubset,
    LayerwiseSubset,
    OutputFirstSubset,
    RandomSubset,
    WeightSubset,
    make_strategy,
    subset_size,
)

__all__ = [
    "FullSubset",
    "LayerwiseSubset",
    "OutputFirstSubset",
    "RandomSubset",
    "WeightSubset",
    "make_strategy",
    "subset_size",
]
