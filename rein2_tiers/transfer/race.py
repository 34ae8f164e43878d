"""The factory side of the race on a new task: inner steps to a first agent confirmed a solver.

A solver scores >= the leaf env's ``reward_threshold`` (``inner.families.solve_threshold``:
CartPole 475, Acrobot -100) on 100 fresh episodes.

``race_top`` gives one top (trained, untrained, or the plain two-tier meta-learner: context
``zeros``) one new task and a budget of inner steps on it:

1. zero-shot: the task's context (a probe: charged) -> the top's deterministic action -> one agent,
   confirmed straight away on 100 fresh episodes (not charged; counted in ``confirmations``);
2. if that fails, the top keeps learning on the task alone, as a two-tier REIN-2 run that starts
   from it: every generated agent's 10 screening episodes are charged; an agent that scores >= the
   threshold on them is confirmed on 100 fresh episodes (not charged); the first one that passes
   ends the race.

``transfer.adapt`` puts a cheaper step between 1 and 2: candidates from the top's own policy,
screened one episode at a time (``how``: ``candidate``).

Confirmation episodes come from their own seed range, fresh at every confirmation, never used by
an evaluation the top learns from.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from rein2_tiers.envs.context_vec import ContextVecEnv
from rein2_tiers.envs.outer_vec import OuterVecEnv
from rein2_tiers.evaluation import Backend
from rein2_tiers.evaluation.greedy import CONFIRM_EPISODES, CONFIRM_SEEDS
from rein2_tiers.inner.families import solve_threshold
from rein2_tiers.transfer.build import TransferConfig, build_top, conditioned_env, leaf_of, score, weights_for

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm


@dataclass
class RaceResult:
    """Inner steps to the first confirmed solver (``None``: not within the budget), and how."""

    steps: int | None
    zero_shot_score: float
    zero_shot_steps: int
    charged: int
    confirmations: list[float] = field(default_factory=list)
    how: str = "none"
    screened: list[int] = field(default_factory=list)
    """Adaptation only (``transfer.adapt``): each charged screening episode's inner steps, in order."""
    agent: Confirmed | None = field(default=None, repr=False)
    """The solver, else the best agent confirmed (the zero-shot one at least); not in ``as_dict``."""

    def as_dict(self) -> dict[str, Any]:
        out = asdict(self)
        del out["agent"]
        return out

    def finish(self, confirm: _Confirmer) -> RaceResult:
        """This result with the confirmer's scores and best agent; returned for the caller's return."""
        self.confirmations, self.agent = list(confirm.scores), confirm.best
        return self


class _Confirmer:
    """Confirms agents on fresh episodes from a seed range no training evaluation draws from."""

    def __init__(self, backend: Backend, env: Any, seed: int) -> None:
        self.backend, self.leaf = backend, leaf_of(env)
        self.threshold = solve_threshold(str(self.leaf.env_id))
        self.rng = np.random.default_rng([seed, 0xC0F1])
        self.scores: list[float] = []
        self.best: Confirmed | None = None
        """The best-scoring agent confirmed so far (the solver, once one passes: the race stops there)."""

    def __call__(self, weights: np.ndarray) -> bool:
        seeds = self.rng.integers(*CONFIRM_SEEDS, size=CONFIRM_EPISODES)
        mean, _ = score(self.backend, self.leaf, weights, seeds)
        self.scores.append(mean)
        solved = mean >= self.threshold
        if self.best is None or solved or mean > self.best.score:
            self.best = Confirmed(weights.copy(), mean, [int(s) for s in seeds], solved)
        return solved


@dataclass(frozen=True)
class Confirmed:
    """An agent (its leaf weights) and its confirmation: mean return over the fresh episodes ``seeds``."""

    weights: np.ndarray
    score: float
    seeds: list[int]
    solved: bool


class _Continue(BaseCallback):
    """Charges every step's inner steps; confirms screened hits; stops at a solver or the budget."""

    def __init__(self, confirm: _Confirmer, charged: int, budget: int) -> None:
        super().__init__()
        self.confirm, self.charged, self.budget = confirm, charged, budget
        self.solved_at: int | None = None

    def _on_step(self) -> bool:
        info = self.locals["infos"][0]
        self.charged += int(info["inner_steps"])
        ((leaf, screened),) = info["scores"].items()
        if self.charged > self.budget:  # the step that crossed the budget cannot count
            return False
        if screened >= self.confirm.threshold and self.confirm(info["generated"][leaf]):
            self.solved_at = self.charged
            return False
        return self.charged < self.budget


def start_race(
    cfg: TransferConfig,
    model: BaseAlgorithm | Mapping[str, Any] | None,
    kwargs: Mapping[str, Any],
    seed: int,
    backend: Backend,
) -> tuple[ContextVecEnv | OuterVecEnv, BaseAlgorithm, _Confirmer, np.ndarray, int, RaceResult]:
    """The top on the new task and its zero-shot agent, confirmed: env, top, confirmer, context,
    the context's cost (charged) and the result so far (``steps`` set if the agent is a solver).

    ``model``: the trained top (its parameters are copied into a fresh top on the new task), its
    parameters (SB3's ``get_parameters()`` form, e.g. ``transfer.top_file.TopFile.parameters``), or
    ``None`` for an untrained top built from ``cfg`` with ``seed``.
    """
    env = conditioned_env(cfg, [dict(kwargs)], seed, backend)
    env.seed(seed)
    top = build_top(cfg, env, seed)
    if model is not None:
        params = dict(model) if isinstance(model, Mapping) else model.get_parameters()
        # SB3 types the dict as tensors; it is (and set_parameters takes) one state dict per module.
        top.set_parameters(params, exact_match=True)  # type: ignore[arg-type]
    confirm = _Confirmer(backend, env, seed)
    obs = env.reset()
    charged = 0
    if isinstance(env, ContextVecEnv):
        charged, env.pending[:] = int(env.pending.sum()), 0
    action, _ = top.predict(obs, deterministic=True)
    solved = confirm(weights_for(env, action[0]))
    result = RaceResult(charged if solved else None, confirm.scores[0], charged, charged, how="zero-shot")
    if not solved:
        result.how = "none"
    return env, top, confirm, obs, charged, result


def continue_race(
    top: BaseAlgorithm, confirm: _Confirmer, charged: int, budget: int
) -> tuple[int | None, int]:
    """The top keeps learning on the task (two-tier REIN-2): the solve's inner steps (or ``None``)
    and the steps charged, starting from ``charged``."""
    callback = _Continue(confirm, charged, budget)
    top.learn(total_timesteps=10**9, callback=callback, reset_num_timesteps=False)
    return callback.solved_at, callback.charged


def race_top(
    cfg: TransferConfig,
    model: BaseAlgorithm | Mapping[str, Any] | None,
    kwargs: Mapping[str, Any],
    seed: int,
    budget: int,
    backend: Backend,
    *,
    continue_learning: bool = True,
) -> RaceResult:
    """One top on one new task (leaf and episodes seeded by ``seed``): see the module docstring."""
    _, top, confirm, _, charged, result = start_race(cfg, model, kwargs, seed, backend)
    if result.steps is not None or not continue_learning:
        return result.finish(confirm)
    result.steps, result.charged = continue_race(top, confirm, charged, budget)
    result.how = "continued" if result.steps is not None else "none"
    return result.finish(confirm)
