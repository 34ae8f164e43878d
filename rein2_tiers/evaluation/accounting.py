"""Steps-to-solve arithmetic every race report shares: unsolved runs, medians, break-even.

A run that found no confirmed solver has ``None`` steps: a median counts it as slower than any
solved run, a mean counts it at the budget, and a pre-trained agent breaks even after
``cost / saved`` new tasks, where ``saved`` is the mean steps it saves per task.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def capped(steps: int | float | None, budget: int) -> float:
    """Steps to a solver, an unsolved run (``None``) counted at the budget."""
    return float(budget) if steps is None else float(min(steps, budget))


def median_steps(values: Sequence[int | float | None]) -> float | None:
    """Median with an unsolved run counted as infinitely slow; None if the median run is unsolved."""
    if not values:
        return None
    m = float(np.median([math.inf if v is None else v for v in values]))
    return None if math.isinf(m) or math.isnan(m) else m


def break_even(
    cost: float, ours: Sequence[float | None], theirs: Sequence[float | None], budget: int
) -> tuple[float, float]:
    """(steps saved per new task, new tasks until ``cost`` is paid back; inf if nothing is saved).

    ``ours`` / ``theirs``: steps to a solver on the same new tasks, unsolved counted at ``budget``.
    """
    saved = float(np.mean([capped(v, budget) for v in theirs])) - float(
        np.mean([capped(v, budget) for v in ours])
    )
    return saved, cost / saved if saved > 0 else math.inf
