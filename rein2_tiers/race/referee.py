"""The race's referee: 10-episode checkpoints, 100-episode confirmations, on seeds no one trains on.

One referee for every contestant. Every ``every`` env steps the contestant's current greedy policy
plays 10 fresh episodes (a checkpoint); at a 10-episode mean >= the task's threshold the same
policy plays 100 more (a confirmation), and :class:`Solved` ends the contestant's run at the first
policy whose 100-episode mean passes too. The referee's own episode steps are charged to no one
but counted apart (``check_steps``, ``confirm_steps``), so every accounting can be read off.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from rein2_tiers.evaluation.greedy import CONFIRM_EPISODES, CONFIRM_SEEDS, Policy
from rein2_tiers.race.task import Task

EVAL_EPISODES = 10
"""Episodes of a checkpoint."""
# Disjoint episode-seed ranges (training envs use the small run seeds themselves).
FITNESS_SEEDS = (2**20, 2**30)
EVAL_SEEDS = (2**30, 2**30 + 2**29)
HANDOVER_SEEDS = (2**31, 2**32 - 1)
"""A contestant's own hand-over screens (REIN-2's ``evaluation.handover_episodes``)."""


class Solved(Exception):
    """Raised from inside a contestant's loop when the referee confirms a solver."""


class Referee:
    """Checkpoint evaluations (10 episodes) and confirmations (100 episodes) on fresh seeds."""

    def __init__(self, task: Task, seed: int, every: int, log: str = "") -> None:
        self.task, self.log = task, log  # log: a prefix for progress lines on stderr, or ""
        self.threshold = task.threshold
        self.every, self.next = every, every
        self.eval_rng = np.random.default_rng([seed, 1])
        self.confirm_rng = np.random.default_rng([seed, 2])
        self.curve: list[tuple[int, float]] = []
        self.confirmations: list[dict[str, float]] = []
        self.first_hit: int | None = None
        self.confirmed: int | None = None
        self.extra: dict[str, Any] = {}
        self.check_steps = 0
        self.confirm_steps = 0

    def due(self, steps: int) -> bool:
        return steps >= self.next

    def _say(self, text: str) -> None:
        if self.log:
            print(f"  {self.log} {text}", file=sys.stderr, flush=True)

    def check(self, steps: int, act: Policy) -> None:
        """A checkpoint at ``steps``; a confirmation (maybe :class:`Solved`) if it reaches the threshold."""
        while self.next <= steps:
            self.next += self.every
        returns, used = self.task.play(act, self.eval_rng.integers(*EVAL_SEEDS, size=EVAL_EPISODES))
        self.check_steps += used
        score = float(returns.mean())
        self.curve.append((steps, score))
        self._say(f"{steps} steps: 10-episode mean {score:.1f}")
        if score >= self.threshold:
            self.confirm(steps, act, score)

    def confirm_score(self, act: Policy) -> float:
        """100 fresh confirmation episodes of ``act`` (counted in ``confirm_steps``): their mean."""
        seeds = self.confirm_rng.integers(*CONFIRM_SEEDS, size=CONFIRM_EPISODES)
        returns, used = self.task.play(act, seeds)
        self.confirm_steps += used
        return float(returns.mean())

    def confirm(self, steps: int, act: Policy, score: float) -> None:
        """A policy whose 10-episode mean reached the threshold: 100 fresh episodes; Solved if it holds."""
        if self.first_hit is None:
            self.first_hit = steps
        score100 = self.confirm_score(act)
        self.confirmations.append({"env_steps": steps, "score_10": score, "score_100": score100})
        self._say(f"{steps} steps: 100-episode mean {score100:.1f}")
        if score100 >= self.threshold:
            self.confirmed = steps
            raise Solved


class RefereeCallback(BaseCallback):
    """The referee inside an SB3 ``learn()``: a checkpoint whenever ``num_timesteps`` passes the next one."""

    def __init__(self, referee: Referee, act: Policy) -> None:
        super().__init__()
        self.referee, self.act = referee, act

    def _on_step(self) -> bool:
        if self.referee.due(self.num_timesteps):
            self.referee.check(self.num_timesteps, self.act)
        return True
