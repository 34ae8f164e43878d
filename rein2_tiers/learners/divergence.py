"""Turn a meta-learner whose SB3 update blew up into one clear error instead of a torch traceback.

Why it happens (measured in docs/record/table1.md): PPO's probability ratio is the product of
k per-dimension ratios. Adam moves each of the k action means by about ``learning_rate`` per
step whatever k is, so the log-ratio grows with k and, for k in the thousands, ``exp`` overflows
float32 in one or two steps; the clipped objective then takes ``-inf * advantage``, the
gradient is NaN and gradient clipping cannot repair it. torch then refuses a Normal with a NaN
mean (a ValueError deep inside SB3).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch
from stable_baselines3.common.base_class import BaseAlgorithm

from rein2_tiers.errors import DivergenceError


def has_finite_weights(model: BaseAlgorithm) -> bool:
    """True when every parameter of the SB3 policy is finite."""
    with torch.no_grad():
        return all(bool(torch.isfinite(p).all()) for p in model.policy.parameters())


@contextmanager
def divergence_as_error(node: str, model: BaseAlgorithm) -> Iterator[None]:
    """Re-raise an exception from ``model.learn`` as DivergenceError when the policy holds NaN/inf.

    Any other exception passes through untouched: only a diverged policy is reworded.
    """
    try:
        yield
    except (ValueError, RuntimeError) as err:
        if has_finite_weights(model):
            raise
        raise DivergenceError(_message(node, model)) from err
    if not has_finite_weights(model):
        raise DivergenceError(_message(node, model))


def _message(node: str, model: BaseAlgorithm) -> str:
    k = int(model.action_space.shape[0]) if model.action_space.shape else 1
    lr = model.learning_rate if isinstance(model.learning_rate, float) else "scheduled"
    return (
        f"meta-learner {node!r} diverged: its {type(model).__name__} update made the policy weights "
        f"NaN/inf (action dimensions k = {k}, learning_rate = {lr}). The probability ratio multiplies "
        "k per-dimension ratios, so a step size that suits a small k overflows for a large one: lower "
        "learning_rate (about in proportion to 1/k) or set learner.kwargs.target_kl"
    )
