"""Aliases and the small Protocols that several layers share (numpy only)."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

NodeId = str
"""A node of the hierarchy: its ``id`` in the config (also its agent id in the factory)."""

Weights = npt.NDArray[np.float32]
"""A learner's acting weights as one flat float32 vector, in ``parameters_to_vector`` order."""


class WeightHolder(Protocol):
    """Something that keeps a child's weights (an ``SB3Learner``): read all, write a subset."""

    def get_flat(self) -> Weights: ...

    def write_subset(self, indices: npt.NDArray[np.int64], values: np.ndarray) -> None: ...


class OuterLike(Protocol):
    """The part of an outer env that a parent's rollout of a meta-learner child uses."""

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]: ...

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]: ...
