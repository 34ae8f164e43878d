"""Paired comparison of two race contestants over the same seeds: how sure is a lead?

Per task, contestant A against reference B on every seed both ran: the ratio of their median
steps (A / B) with a 95 % bootstrap interval (seeds resampled in pairs), and a two-sided paired
sign-flip permutation test on the per-seed log step ratios (exact up to 20 seeds, else 100 000
random flips). An unsolved run counts at the budget, so it can only make its contestant look
faster than it was, never slower.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from rein2_tiers.evaluation.accounting import capped

RESAMPLES = 10_000
EXACT_UP_TO = 20
KEYS = {"confirmed": "confirmed_env_steps", "all-in": "all_in_env_steps"}


@dataclass(frozen=True)
class Paired:
    """A against B on one task and one accounting."""

    env: str
    a: str
    b: str
    accounting: str
    seeds: int
    median_a: float
    median_b: float
    ratio: float
    low: float
    high: float
    p: float

    def line(self) -> str:
        return (
            f"{self.env} {self.accounting}: {self.a} / {self.b} = {self.ratio:.2f} "
            f"[{self.low:.2f}, {self.high:.2f}] (medians {self.median_a / 1000:.1f}k / "
            f"{self.median_b / 1000:.1f}k, {self.seeds} seeds, paired p = {self.p:.4f})"
        )


def _sign_flip_p(d: np.ndarray, rng: np.random.Generator) -> float:
    n = len(d)
    if n <= EXACT_UP_TO:
        signs = np.array(list(itertools.product((1.0, -1.0), repeat=n)))
    else:
        signs = rng.choice((1.0, -1.0), size=(100_000, n))
    observed = abs(d.mean())
    return float(np.mean(np.abs(signs @ d / n) >= observed - 1e-12))


def compare(a: np.ndarray, b: np.ndarray, seed: int = 0) -> tuple[float, float, float, float]:
    """(ratio of medians, its 95 % bootstrap interval, paired p) of steps ``a`` against ``b``."""
    rng = np.random.default_rng(seed)
    ratio = float(np.median(a) / np.median(b))
    picks = rng.integers(0, len(a), size=(RESAMPLES, len(a)))
    boot = np.median(a[picks], axis=1) / np.median(b[picks], axis=1)
    low, high = (float(x) for x in np.percentile(boot, [2.5, 97.5]))
    return ratio, low, high, _sign_flip_p(np.log(a) - np.log(b), rng)


def paired(results: Sequence[dict[str, Any]], reference: str) -> list[Paired]:
    """Every other contestant against ``reference``, per task and accounting (seeds both ran)."""
    out = []
    for env in dict.fromkeys(r["env"] for r in results):
        rows = [r for r in results if r["env"] == env]
        ref = {r["seed"]: r for r in rows if r["algo"] == reference}
        for algo in dict.fromkeys(r["algo"] for r in rows if r["algo"] != reference):
            mine = {r["seed"]: r for r in rows if r["algo"] == algo}
            seeds = sorted(set(mine) & set(ref))
            if len(seeds) < 2:
                continue
            for accounting, key in KEYS.items():
                a = np.array([capped(mine[s][key], mine[s]["budget"]) for s in seeds])
                b = np.array([capped(ref[s][key], ref[s]["budget"]) for s in seeds])
                ratio, low, high, p = compare(a, b)
                out.append(
                    Paired(env, algo, reference, accounting, len(seeds), float(np.median(a)),
                           float(np.median(b)), ratio, low, high, p)
                )  # fmt: skip
    return out
