"""Weight-subset strategies (the paper's RBV and friends) and the edge subset they produce.

A strategy picks, once per run, which indices of a child's flat weight vector the parent
writes; the other weights keep their initial values. Pure numpy: the same ``rng`` gives the
same indices, so a strategy is unit-testable without SB3. An :class:`EdgeSubset` is the
result for one edge (parent -> child): the indices, where their values sit in the parent's
action, the child's initial values there and how an action becomes weights. The child owns it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
import numpy.typing as npt

from rein2_tiers import registry

ActionMode = Literal["absolute", "offset"]


def subset_size(n_weights: int, fraction: float | None, size: int | None) -> int:
    """Number of weights a strategy selects: an exact ``size``, else ``fraction`` of them (≥ 1).

    The default fraction (the paper's 1 %) lives in the schema, ``StrategyConfig.fraction``.
    """
    if size is not None:
        if size > n_weights:
            raise ValueError(f"size {size} exceeds the child's {n_weights} weights")
        return size
    if fraction is None:
        raise ValueError("a strategy needs a fraction or a size")
    return min(n_weights, max(1, round(fraction * n_weights)))


class WeightSubset(Protocol):
    """Chooses ``k`` of a child's weights.

    ``layer_sizes`` are the sizes of the child's parameter tensors in flat-vector order
    (e.g. ``[256, 64, 4096, 64, 128, 2]`` for a [64, 64] Q-net on CartPole).
    Returns sorted, unique int64 indices into the flat vector. A strategy may also define
    ``size(n_weights, fraction, size) -> k`` (default: :func:`subset_size`).
    """

    def select(self, layer_sizes: Sequence[int], k: int, rng: np.random.Generator) -> np.ndarray: ...


class RandomSubset:
    """The paper's Randomized Batch Vector: k indices uniformly at random."""

    size = staticmethod(subset_size)

    def select(self, layer_sizes: Sequence[int], k: int, rng: np.random.Generator) -> np.ndarray:
        n = int(sum(layer_sizes))
        return np.sort(rng.choice(n, size=k, replace=False)).astype(np.int64)


class LayerwiseSubset:
    """Stratified RBV: every parameter tensor gets its share of k (at least one each when k allows)."""

    size = staticmethod(subset_size)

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

    size = staticmethod(subset_size)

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

    @staticmethod
    def size(n_weights: int, fraction: float | None, size: int | None) -> int:
        return n_weights

    def select(self, layer_sizes: Sequence[int], k: int, rng: np.random.Generator) -> np.ndarray:
        return np.arange(int(sum(layer_sizes)), dtype=np.int64)


def make_strategy(name: str) -> WeightSubset:
    """Instantiate a registered strategy by name."""
    return registry.resolve("strategy", name)()


def strategy_size(strategy: WeightSubset, n_weights: int, fraction: float | None, size: int | None) -> int:
    """``strategy.size(...)`` when the strategy defines it, else :func:`subset_size`."""
    rule = getattr(strategy, "size", subset_size)
    return int(rule(n_weights, fraction, size))


@dataclass(frozen=True, eq=False)
class EdgeSubset:
    """The weights one parent writes in one child: everything about an edge's subset in one place.

    Attributes:
        indices: sorted int64 indices into the child's flat weight vector.
        action: the slice of the parent's action that holds this child's values.
        initial: the child's weights at ``indices`` when the run was built (float32).
        mode: ``offset`` (weight = initial + scale * a) or ``absolute`` (weight = scale * a).
        scale: the scale of the action: one number, or one per weight (``input_scales``).
        bound: the action's half-width (``outer.action_bound``); actions are clipped to it.
    """

    indices: npt.NDArray[np.int64]
    action: slice
    initial: npt.NDArray[np.float32]
    mode: ActionMode = "offset"
    scale: float | npt.NDArray[np.float32] = 1.0
    bound: float = 1.0

    @property
    def size(self) -> int:
        """How many weights the parent writes (this child's share of its action dimension)."""
        return int(self.indices.size)

    def values(self, action: np.ndarray) -> npt.NDArray[np.float32]:
        """The weight values that this child's part of a parent's (whole) action generates."""
        scaled = self.scale * np.clip(action[self.action], -self.bound, self.bound).astype(np.float32)
        return scaled + self.initial if self.mode == "offset" else scaled

    @property
    def max_scale(self) -> float:
        """The largest scale of any of its weights (bounds of what the parent can generate)."""
        return float(np.max(self.scale))

    def write(self, weights: np.ndarray, values: np.ndarray) -> None:
        """Write ``values`` (from :meth:`values`) into the child's flat ``weights`` in place."""
        weights[self.indices] = values


def edge_subsets(
    indices: Sequence[npt.NDArray[np.int64]],
    initial: Sequence[np.ndarray],
    mode: ActionMode = "offset",
    scale: float = 1.0,
    *,
    shared: bool = False,
    bound: float = 1.0,
) -> list[EdgeSubset]:
    """One parent's subsets, laid out one after another in its action (children in config order).

    ``shared``: every subset reads the same slice, the start of the action (equal sizes needed).
    """
    subsets: list[EdgeSubset] = []
    start = 0
    for idx, values in zip(indices, initial, strict=True):
        sl = slice(start, start + int(idx.size))
        if shared and sl.stop - sl.start != (subsets[0].size if subsets else sl.stop - sl.start):
            raise ValueError("shared subsets need one size")
        subsets.append(EdgeSubset(idx, sl, np.asarray(values, np.float32)[idx].copy(), mode, scale, bound))
        start = 0 if shared else sl.stop
    return subsets


def input_scales(
    indices: npt.NDArray[np.int64],
    first_layer: tuple[int, int],
    low: npt.NDArray[np.floating],
    high: npt.NDArray[np.floating],
    scale: float,
) -> npt.NDArray[np.float32]:
    """Per-weight scales: a first-layer weight's ``scale`` over half its input's bound width.

    Writing ``w = s / h_i * a`` on raw input ``x_i`` acts like ``s * a`` on ``x_i / h_i``, the
    input rescaled to about [-1, 1]; unbounded inputs (CartPole's velocities) keep ``scale``. The
    flat layout is torch's: the first weight tensor is (out, in) row-major, so weight ``j`` reads
    input ``j % in``; biases and later layers keep ``scale``.
    """
    n_in, n_out = first_layer
    half = (np.asarray(high, np.float64).ravel() - np.asarray(low, np.float64).ravel()) / 2.0
    if half.size != n_in:
        raise ValueError(f"observation bounds have {half.size} entries for {n_in} inputs")
    bounded = np.isfinite(half) & (half > 0)
    per_input = np.ones_like(half)
    per_input[bounded] = 1.0 / half[bounded]
    scales = np.full(indices.size, scale, np.float64)
    in_first = indices < n_in * n_out
    scales[in_first] *= per_input[indices[in_first] % n_in]
    return scales.astype(np.float32)
