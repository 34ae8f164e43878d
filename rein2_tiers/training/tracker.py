"""Keeps the best generated agent of one leaf, confirmed on fresh episodes.

A 10-episode score is optimistic for the luckiest of thousands of agents, so a candidate
that matches or beats the best screening score is re-scored on ``recheck`` fresh episodes,
and the best is the agent with the highest re-checked score (``recheck`` 0: the best screening
score, as the paper keeps it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rein2_tiers.config.schema import EnvConfig
from rein2_tiers.evaluation.base import SEED_HIGH, Backend, EvalJob, EvalResult
from rein2_tiers.learners.forward import MLPSpec


@dataclass
class BestTracker:
    leaf: str
    env: EnvConfig
    spec: MLPSpec
    recheck: int
    rng: np.random.Generator
    best_weights: np.ndarray | None = None
    best_screen: float = -np.inf
    best_score: float = -np.inf
    rechecks: int = field(default=0)
    floor: float = -np.inf
    """No screening score can be lower (the env's lowest return; -inf: unknown)."""
    final_env: EnvConfig | None = None
    """The env of the final score, when screening stops episodes early (``env`` otherwise)."""

    @property
    def whole_env(self) -> EnvConfig:
        """The env of the final score: ``final_env``, or ``env`` when screening plays it whole."""
        return self.final_env if self.final_env is not None else self.env

    def fresh_seeds(self, n: int) -> tuple[int, ...]:
        return tuple(int(s) for s in self.rng.integers(0, SEED_HIGH, size=n))

    def upcoming_rechecks(self, agents: int) -> list[tuple[int, ...]]:
        """The seeds the next ``agents`` re-checks will draw, without drawing them; [] unless the
        next offer is sure to be re-checked (the best screening score is still at the floor).

        Later ones assume every earlier agent is re-checked too (a wrong guess only costs time:
        :class:`~rein2_tiers.evaluation.prefetch.PrefetchBackend` serves exact matches only).
        """
        if self.best_screen > self.floor or self.recheck == 0:
            return []
        peek = np.random.Generator(type(self.rng.bit_generator)())
        peek.bit_generator.state = self.rng.bit_generator.state
        return [tuple(int(s) for s in peek.integers(0, SEED_HIGH, size=self.recheck)) for _ in range(agents)]

    def score(
        self, backend: Backend, weights: np.ndarray, episodes: int, *, final: bool = False
    ) -> tuple[EvalResult, tuple[int, ...]]:
        """Score on fresh episodes (``final``: whole episodes of ``final_env``); returns the result and
        the episode seeds it used."""
        seeds = self.fresh_seeds(episodes)
        env = self.whole_env if final else self.env
        return backend.evaluate([EvalJob(env, self.spec, weights, seeds, self.leaf)])[0], seeds

    def offer(self, backend: Backend, weights: np.ndarray, screen: float) -> bool:
        """Consider a generated agent; return True when it becomes the new best."""
        if screen < self.best_screen:
            return False
        if self.recheck:
            self.rechecks += 1
            confirmed = self.score(backend, weights, self.recheck)[0].mean
        else:  # no re-check: the best agent is the best screened one
            confirmed = screen
        self.best_screen = max(self.best_screen, screen)
        if confirmed <= self.best_score:
            return False
        self.best_score, self.best_weights = confirmed, weights.copy()
        return True

    def state(self) -> dict[str, Any]:
        return {
            "best_screen": self.best_screen,
            "best_score": self.best_score,
            "rechecks": self.rechecks,
            "rng": self.rng.bit_generator.state,
        }

    def load_state(self, state: dict[str, Any], best_weights: np.ndarray | None) -> None:
        self.best_screen = float(state["best_screen"])
        self.best_score = float(state["best_score"])
        self.rechecks = int(state["rechecks"])
        self.rng.bit_generator.state = state["rng"]
        self.best_weights = best_weights
