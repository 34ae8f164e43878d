"""The evaluation contract shared by every backend.

A job is "run these greedy episodes of this acting network with these weights in this
env"; every episode ``i`` starts from ``env.reset(seed=seeds[i])``, so two backends given
the same job return the same per-episode returns.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import gymnasium as gym
import numpy as np

from rein2_tiers.config.schema import EnvConfig, EvaluationConfig
from rein2_tiers.errors import ConfigError, EvaluationError
from rein2_tiers.inner.batch import NATIVE_BATCHES, has_native_batch, lowest_return
from rein2_tiers.inner.batch_base import RESET_BOUNDS
from rein2_tiers.learners.forward import MLPSpec

SEED_HIGH = 2**31 - 1
"""Episode seeds are drawn from [0, SEED_HIGH): valid for every gymnasium env and for SB3."""


@dataclass(frozen=True, eq=False)
class EvalJob:
    """Greedy episodes of one generated agent."""

    env: EnvConfig
    spec: MLPSpec
    weights: np.ndarray
    seeds: tuple[int, ...]
    name: str = field(default="agent")

    def __post_init__(self) -> None:
        if not np.all(np.isfinite(self.weights)):
            raise EvaluationError(f"generated agent {self.name!r} has NaN or inf weights")


@dataclass(frozen=True)
class EvalResult:
    """Per-episode returns and the inner-environment steps they cost.

    ``lengths``: per-episode steps (they sum to ``steps``), when the backend reports them.
    """

    returns: np.ndarray
    steps: int
    lengths: np.ndarray | None = field(default=None, compare=False)

    @property
    def mean(self) -> float:
        return float(np.mean(self.returns))


def screening_env(
    env: EnvConfig, max_steps: int | None, reset_bounds: Sequence[float] | None = None
) -> EnvConfig:
    """``env`` with its episodes stopped after ``max_steps`` (``evaluation.screen_max_steps``), never
    after more steps than its own limit, and started in ``reset_bounds``
    (``evaluation.screen_reset_bounds``); ``env`` itself when both are None."""
    if reset_bounds is not None:
        if not has_native_batch(env.id):
            raise ConfigError(
                "evaluation.screen_reset_bounds",
                f"{env.id} has no start drawn in [low, high] that rein2 knows; it applies to "
                f"{', '.join(NATIVE_BATCHES)}",
            )
        env = env.model_copy(update={"kwargs": {**env.kwargs, RESET_BOUNDS: list(reset_bounds)}})
    if max_steps is None:
        return env
    own = env.kwargs.get("max_episode_steps")
    if own is None:
        try:
            own = gym.spec(env.id).max_episode_steps
        except gym.error.Error:  # an unregistered id fails later, where the env is built, with its own error
            own = None
    steps = max_steps if own is None else min(int(own), max_steps)
    screened = env.model_copy(update={"kwargs": {**env.kwargs, "max_episode_steps": steps}})
    if steps == max_steps:  # the cut, not the env's own limit, ends its episodes
        _refuse_a_cut_everyone_passes(screened, steps)
    return screened


def screened(env: EnvConfig, evaluation: EvaluationConfig) -> EnvConfig:
    """``env`` as screening and re-check episodes play it under ``evaluation``."""
    return screening_env(env, evaluation.screen_max_steps, evaluation.screen_reset_bounds)


def _refuse_a_cut_everyone_passes(env: EnvConfig, steps: int) -> None:
    """A cut so short that a truncated episode already scores the threshold passes every agent."""
    floor = lowest_return(env.id, env.kwargs)  # -inf unless every step's reward is bounded below
    try:
        threshold = gym.spec(env.id).reward_threshold
    except gym.error.Error:  # an unregistered id fails where the env is built, with its own error
        return
    if threshold is not None and floor >= threshold:
        least = int(threshold / (floor / steps)) + 1
        raise ConfigError(
            "evaluation.screen_max_steps",
            f"{steps} passes every agent: an episode of {env.id} cut there scores at least {floor:g}, "
            f"which reaches its threshold {threshold:g}; cut at {least} steps or more",
        )


class Backend(Protocol):
    """Runs evaluation jobs. ``evaluate`` returns one result per job, in order."""

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]: ...

    def close(self) -> None: ...


def check_actions(actions: np.ndarray, name: str) -> np.ndarray:
    """Refuse NaN actions with an error that names the agent (they would corrupt the env)."""
    if actions.dtype.kind == "f" and not np.all(np.isfinite(actions)):
        raise EvaluationError(f"generated agent {name!r} produced NaN or inf actions")
    return actions


def env_key(env: EnvConfig) -> tuple[str, str]:
    """A hashable identity for an env config (kwargs may hold unhashable values)."""
    return env.id, repr(sorted(env.kwargs.items()))
