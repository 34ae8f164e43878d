"""A cheap adaptation phase for a trained top whose zero-shot agent failed its confirmation.

The repair of ``transfer.race`` (the top keeps learning, 10 screening episodes per meta-step)
costs 5 000+ inner steps. Here the top instead proposes candidates for the same context: K draws
from its own Gaussian policy (its learned std times ``sigma_mult``; ``sigma_abs`` replaces the std
by a constant: plain perturbations of the deterministic action). Each candidate is screened on
ONE episode first: a failing agent's episode is short, so screening many costs little. Only a
candidate whose first episode scores >= the threshold gets its further screening episodes (one at
a time, stopping at the first below it), and only one that passes all of them is confirmed on 100
fresh episodes (not charged, counted in ``confirmations``). With ``cut``, a screening episode stops
at the family's ``screen_cut`` (Acrobot: 101 steps), past which it cannot reach the threshold: the
same candidates pass and fail, each failure costs at most the cut. Every screening step is charged; the
episode that crosses the budget ends the race and nothing it found counts. After the K
candidates, if budget remains, the old repair (``continue_race``) is the fallback.

Screening episodes come from their own seed range, below the confirmation seeds.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import torch

from rein2_tiers.envs.children import LeafChild
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import Backend, screening_env
from rein2_tiers.inner.families import family_of
from rein2_tiers.transfer.build import TransferConfig, leaf_of, score, weights_for
from rein2_tiers.transfer.race import CONFIRM_SEEDS, RaceResult, continue_race, start_race

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm


@dataclass(frozen=True)
class Adapt:
    """The adaptation's settings; the defaults are the tuning's choice (seeds 0-2,
    docs/record/transfer.md, "What we tried")."""

    candidates: int = 200
    sigma_mult: float = 1.0
    sigma_abs: float | None = None
    screen_episodes: int = 2
    fallback: bool = True
    cut: bool = False
    """Stop screening episodes at the family's ``screen_cut`` (exact: no verdict changes)."""

    def __post_init__(self) -> None:
        if self.candidates < 0 or self.screen_episodes < 1 or self.sigma_mult < 0:
            raise ConfigError(
                "adapt", f"needs candidates >= 0, screen_episodes >= 1, sigma_mult >= 0: {self}"
            )

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def candidate_actions(
    top: BaseAlgorithm, obs: np.ndarray, adapt: Adapt, rng: np.random.Generator
) -> np.ndarray:
    """K actions around the top's mean action for context ``obs[0]``, clipped as ``predict`` clips."""
    obs_t, _ = top.policy.obs_to_tensor(obs)
    with torch.no_grad():
        dist = top.policy.get_distribution(obs_t).distribution  # type: ignore[operator]
    mean = dist.mean[0].cpu().numpy().astype(np.float64)
    std = dist.stddev[0].cpu().numpy().astype(np.float64)
    scale = np.full_like(std, adapt.sigma_abs) if adapt.sigma_abs is not None else adapt.sigma_mult * std
    draws = mean + scale * rng.standard_normal((adapt.candidates, mean.size))
    space = top.action_space
    return np.clip(draws, space.low, space.high)  # type: ignore[attr-defined]


def screening_leaf(leaf: LeafChild, cut: bool) -> LeafChild:
    """``leaf``, or with ``cut`` a copy whose episodes stop at the family's ``screen_cut``."""
    steps = family_of(leaf.env_id).screen_cut if cut else None
    return leaf if steps is None else replace(leaf, env=screening_env(leaf.env, steps))


def race_adaptive(
    cfg: TransferConfig,
    model: BaseAlgorithm | Mapping[str, Any] | None,
    kwargs: Mapping[str, Any],
    seed: int,
    budget: int,
    backend: Backend,
    adapt: Adapt,
) -> RaceResult:
    """One top on one new task: zero-shot, then screened candidates, then (optionally) the repair."""
    env, top, confirm, obs, charged, result = start_race(cfg, model, kwargs, seed, backend)
    if result.steps is not None:
        return result.finish(confirm)
    rng = np.random.default_rng([seed, 0xADA7])
    leaf = screening_leaf(leaf_of(env), adapt.cut)
    for action in candidate_actions(top, obs, adapt, rng):
        weights = weights_for(env, action.astype(np.float32))
        passed = True
        for _ in range(adapt.screen_episodes):
            mean, steps = score(backend, leaf, weights, [int(rng.integers(0, CONFIRM_SEEDS[0]))])
            charged += steps
            result.screened.append(steps)
            if charged > budget:  # the episode that crossed the budget cannot count
                result.charged = charged
                return result.finish(confirm)
            if mean < confirm.threshold:
                passed = False
                break
        if passed and confirm(weights):
            result.steps, result.charged, result.how = charged, charged, "candidate"
            return result.finish(confirm)
        if charged >= budget:
            break
    result.charged = charged
    if adapt.fallback and charged < budget:
        result.steps, result.charged = continue_race(top, confirm, charged, budget)
        result.how = "continued" if result.steps is not None else "none"
    return result.finish(confirm)


__all__ = ["Adapt", "candidate_actions", "race_adaptive", "screening_leaf"]
