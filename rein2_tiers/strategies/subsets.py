"""Weight-subset strategies (the paper's RBV and friends).

A strategy picks, once per run, which indices of a child's flat weight vector the parent
writes; the other weights keep their initial values. Pure numpy: the same ``rng`` gives the
same indices, so a strategy is unit-testable without SB3.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from rein2_tiers import registry

DEFAULT_FRACTION = 0.01


def subset_size(n_weights: int, fraction: float | None, size: int | None) -> int:
    """Number of weights a strategy selects: an exact ``size``, else ``fraction`` of them (≥ 1)."""
    if size is not None:
        if size > n_weights:
            raise ValueError(f"size {size} exceeds the child's {n_weights} weights")
        return size
    share = DEFAULT_FRACTION if fraction is None else fraction
    return min(n_weights, max(1, round(share * n_weights)))


class WeightSubset(Protocol):
    """Chooses ``k`` of a child's weights.

    ``layer_sizes`` are the sizes of the child's parameter tensors in flat-vector order
    (e.g. ``[256, 64, 4096, 64, 128, 2]`` for a [64, 64] Q-net on CartPole).
    Returns sorted, unique int64 indices into the flat vector.
    """

    def select(self, layer_sizes: Sequence[int], k: int, rng: np.random.Generator) -> np.ndarray: ...


class RandomSubset:
    """The paper's Randomized Batch Vector: k indices uniformly at random."""

    def select(self, layer_sizes: Sequence[int], k: int, rng: np.random.Generator) -> np.ndarray:
        n = int(sum(layer_sizes))
        return np.sort(rng.choice(n, size=k, replace=False)).astype(np.int64)


class LayerwiseSubset:
    """Stratified RBV: every parameter tensor gets its share of k (at least one each when k allows)."""

    def select(self, layer_sizes: Sequence[int], k: int, rng: np.random.Generator) -> np.ndarray:
        sizes = np.asarray(layer_sizes, dtype=np.int64)
        quota = np.floor(k * sizes / sizes.sum()).astype(np.int64)
        if k >= len(sizes):
            quota = np.maximum(quota, 1)
        # Hand out what rounding left over to the largest tensors, never above their size.
        while quota.sum() < k:
            room = np.where(quota < sizes, sizes - quota, 0)
            quota[int(np.argmax(room))] += 1
        while quota.sum() > k:
            quota[int(np.argmax(quota))] -= 1
        offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        picks = [
            off + rng.choice(size, size=q, replace=False)
            for off, size, q in zip(offsets, sizes, quota, strict=True)
        ]
        return np.sort(np.concatenate(picks)).astype(np.int64)


class OutputFirstSubset:
    """The weights nearest the output first: the last tensors, then backwards, randomly within a tensor."""

    def select(self, layer_sizes: Sequence[int], k: int, rng: np.random.Generator) -> np.ndarray:
        sizes = list(layer_sizes)
        offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        picks: list[np.ndarray] = []
        left = k
        for off, size in zip(reversed(offsets.tolist()), reversed(sizes), strict=True):
            take = min(left, size)
            picks.append(off + rng.choice(size, size=take, replace=False))
            left -= take
            if left == 0:
                break
        return np.sort(np.concatenate(picks)).astype(np.int64)


class FullSubset:
    """Every weight (RBV 100 %); ``k`` is ignored."""

    def select(self, layer_sizes: Sequence[int], k: int, rng: np.random.Generator) -> np.ndarray:
        return np.arange(int(sum(layer_sizes)), dtype=np.int64)


def make_strategy(name: str) -> WeightSubset:
    """Instantiate a registered strategy by name."""
    return registry.resolve("strategy", name)()
