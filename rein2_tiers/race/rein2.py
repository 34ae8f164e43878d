"""The REIN-2 contestant: any two-tier config, trained on the referee's clock.

Charged: every inner step the run's evaluation backend plays (a :class:`CountingBackend` under
it): the generated agents' screening episodes and the training loop's re-checks of new bests. A
generated agent whose own screening mean reaches the threshold is a hit. With
``evaluation.handover_episodes`` K > 0, once the referee has turned a hand-over down, a hit first
plays K fresh episodes of REIN-2's own (charged too) and is handed over only if their mean reaches
the threshold, so a lucky agent can cost K episodes instead of a referee's confirmation (on
CartPole's tuning seeds it did not pay: docs/record/race.md). A hit handed over plays the referee's 100
confirmation episodes, like a baseline's checkpoint hit; every ``every`` inner steps the referee
also scores the best screened agent so far on 10 episodes, for the curve. On a family member the
config's leaf env becomes the member (its own kwargs, e.g. a screening cap, kept).
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from stable_baselines3.common.callbacks import BaseCallback

from rein2_tiers.config import parse_config
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import Backend, EvalJob, EvalResult, make_backend
from rein2_tiers.evaluation.greedy import Policy
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.race.cmaes import q_policy
from rein2_tiers.race.referee import HANDOVER_SEEDS, Referee, Solved
from rein2_tiers.race.task import Task
from rein2_tiers.run import train


class CountingBackend:
    """An evaluation backend that counts every inner-env step it runs and remembers the agents' spec."""

    def __init__(self, inner: Backend) -> None:
        self.inner, self.steps = inner, 0
        self.spec: MLPSpec | None = None

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        results = self.inner.evaluate(jobs)
        self.steps += sum(int(r.steps) for r in results)
        if jobs:
            self.spec = jobs[-1].spec
        return results

    def close(self) -> None:
        self.inner.close()


class Rein2Referee(BaseCallback):
    """Confirms screened hits, checks the best agent every ``every`` steps, stops at a solver or budget."""

    def __init__(
        self, referee: Referee, budget: int, counter: CountingBackend, handover: int = 0, seed: int = 0
    ) -> None:
        super().__init__()
        self.referee, self.budget, self.counter = referee, budget, counter
        self.screen_steps, self.best = 0, -math.inf
        self.best_flat: np.ndarray | None = None
        self.solved, self.charged = False, 0
        self.handover, self.handover_steps, self.withheld = handover, 0, 0
        self.handover_rng = np.random.default_rng([seed, 3])  # apart from the referee's [seed, 1|2]

    @property
    def steps(self) -> int:
        """Every inner step played so far (the recorder's re-checks and the hand-over screens included)."""
        return self.counter.steps + self.handover_steps

    def passes_handover(self, act: Policy) -> bool:
        """True at once until the referee has turned down a hand-over; then True only if the mean of
        ``handover`` fresh episodes reaches the threshold."""
        if not self.handover or not self.referee.confirmations:
            return True
        seeds = self.handover_rng.integers(*HANDOVER_SEEDS, size=self.handover)
        returns, used = self.referee.task.play(act, seeds)
        self.handover_steps += used
        if float(returns.mean()) < self.referee.threshold:
            self.withheld += 1
            return False
        return True

    def _on_step(self) -> bool:
        assert self.counter.spec is not None  # the step's screening went through the counter
        spec = self.counter.spec
        try:
            for info in self.locals["infos"]:
                self.screen_steps += int(info["inner_steps"])
                (score,) = info["scores"].values()
                (flat,) = info["generated"].values()
                if score > self.best:
                    self.best, self.best_flat = float(score), np.array(flat, dtype=np.float32)
                if score >= self.referee.threshold:
                    act = q_policy(spec, flat)
                    if self.passes_handover(act):
                        self.referee.confirm(self.steps, act, score)
            if self.referee.due(self.steps) and self.best_flat is not None:
                self.referee.check(self.steps, q_policy(spec, self.best_flat))
        except Solved:
            self.solved = True
        self.charged = self.steps  # the run's own steps so far (not its final check after the race)
        return not self.solved and self.steps < self.budget


def race_config(path: Path, task: Task, seed: int, budget: int) -> dict[str, Any]:
    """The config at ``path`` as the race runs it: its one leaf on the task, ``budget`` meta-steps."""
    data = yaml.safe_load(path.read_text())
    leaves = [n for n in data["hierarchy"]["nodes"] if n.get("env") is not None]
    if len(leaves) != 1 or len(data["hierarchy"]["nodes"]) != 2:
        raise ConfigError(str(path), "the race runs a two-tier config (one meta-learner, one leaf)")
    env = leaves[0]["env"]
    env_id, kwargs = (env["id"], env.get("kwargs", {})) if isinstance(env, dict) else (env, {})
    if task.member:
        same = env_id.split(":")[-1] == task.env_id.split(":")[-1]
        leaves[0]["env"] = {"id": task.env_id, "kwargs": {**(kwargs if same else {}), **task.kwargs}}
    elif env_id != task.env_id:
        raise ConfigError(str(path), f"its leaf trains on {env_id}, not {task.env_id}")
    data["seed"] = seed
    data.setdefault("evaluation", {})["final_episodes"] = 1  # the referee scores, not the final check
    data.setdefault("train", {}).update(
        meta_steps=budget, log_formats=["csv"], progress_bar=False, checkpoint_every=budget
    )
    return data


def rein2_run(path: Path, task: Task, seed: int, budget: int, referee: Referee) -> tuple[int, dict[str, Any]]:
    """REIN-2 with the config at ``path`` on the task until solved or ``budget`` inner steps."""
    data = race_config(path, task, seed, budget)
    counter = CountingBackend(make_backend(data["evaluation"].get("backend", "vector")))
    handover = int(data["evaluation"].get("handover_episodes", 0))
    callback = Rein2Referee(referee, budget, counter, handover, seed)
    (meta,) = [n["id"] for n in data["hierarchy"]["nodes"] if n.get("env") is None]
    try:
        with tempfile.TemporaryDirectory() as out:
            train(parse_config(data), out_dir=out, backend=counter, callbacks={meta: callback})
    finally:
        counter.close()
    referee.extra["screen_env_steps"] = callback.screen_steps
    referee.extra["recheck_env_steps"] = callback.charged - callback.screen_steps - callback.handover_steps
    referee.extra["handover_env_steps"] = callback.handover_steps
    referee.extra["withheld_hits"] = callback.withheld
    return callback.charged, {"config": str(path), "best_screen": callback.best}
