"""What a conditioned top observes of one child's task: its descriptor, or a probe of its env.

Two settings (docs/factory.md, "Tasks never seen"):

- ``descriptor`` (privileged, as hypernetwork zero-shot work): the task's env kwargs as a
  fixed-length vector: ``force_sign`` and the four ``obs_signs`` (+-1), then each CartPole physics
  constant as ``log(value / CartPole-v1's)`` (``inner.family.task_descriptor``).
- ``probe`` (no descriptor: only what the hierarchy itself sees, as context-based meta-RL): one
  fixed open-loop episode on the child's env, action 1 for ``k`` steps then action 0 for ``k``;
  the features are the two observation changes, each dimension divided by its change on
  CartPole-v1, so they read about +-1. With flipped signs they flip: the feature of dimension
  ``i`` is ``force_sign * obs_sign_i`` times a physics-dependent magnitude, the very product
  that the ideal linear weights carry. Its steps are inner steps, charged to whoever asks.
- ``probe_sign``: the same probe episode, only the signs of its features (+-1): the task's
  sign pattern up to the mirror symmetry, with the physics magnitudes dropped.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np

from rein2_tiers.errors import ConfigError
from rein2_tiers.inner.batch import make_episode_batch
from rein2_tiers.inner.family import TRANSFORM_NAMES, task_descriptor
from rein2_tiers.inner.physics import CARTPOLE_PARAM_NAMES

ContextMode = Literal["descriptor", "probe", "probe_sign"]
CONTEXT_MODES: tuple[str, ...] = ("descriptor", "probe", "probe_sign")
DESCRIPTOR_SIZE = 1 + 4 + len(CARTPOLE_PARAM_NAMES)
PROBE_STEPS = 5
PROBE_SIZE = 8
CONTEXT_BOUND = 5.0
"""Both contexts are clipped to +-this (the observation Box of the conditioned top)."""

# Each dimension's observation change over the two probe phases on CartPole-v1 (seed-averaged
# magnitudes, k = 5): dividing by them puts the default task's features near +-1.
_PROBE_SCALE = np.array([0.045, 0.98, 0.06, 1.5, 0.07, 0.97, 0.1, 1.3], np.float64)


def context_size(mode: str) -> int:
    """The length of one child's context vector."""
    if mode == "descriptor":
        return DESCRIPTOR_SIZE
    if mode in ("probe", "probe_sign"):
        return PROBE_SIZE
    raise ConfigError("context", f"unknown context {mode!r}; known: {', '.join(CONTEXT_MODES)}")


def descriptor(kwargs: Mapping[str, Any]) -> np.ndarray:
    """The privileged descriptor of a CartPole-family task (``inner.family.task_descriptor``), clipped."""
    unknown = set(kwargs) - {*CARTPOLE_PARAM_NAMES, *TRANSFORM_NAMES, "max_episode_steps"}
    if unknown:
        raise ConfigError("kwargs", f"no descriptor for kwargs {sorted(unknown)}")
    return np.clip(task_descriptor(dict(kwargs)), -CONTEXT_BOUND, CONTEXT_BOUND)


def probe(env_id: str, kwargs: Mapping[str, Any], seed: int, k: int = PROBE_STEPS) -> tuple[np.ndarray, int]:
    """The probe features of one task and the inner steps the probe episode took.

    The episode starts from ``reset(seed=seed)``; if it ends early, the last observation stands
    for the rest (a task whose pole falls in ``2k`` pushes reads as saturated features).
    """
    batch = make_episode_batch(env_id, dict(kwargs), 1)
    try:
        obs = [batch.reset([seed])[0].astype(np.float64)]
        steps = 0
        for t in range(2 * k):
            if batch.active.size == 0:
                obs.append(obs[-1])
                continue
            o, _, _ = batch.step(np.array([1 if t < k else 0]))
            steps += 1
            obs.append(o[0].astype(np.float64) if o.shape[0] else obs[-1])
    finally:
        batch.close()
    first, second = obs[k] - obs[0], obs[2 * k] - obs[k]
    features = np.concatenate([first, second]) / _PROBE_SCALE
    return np.clip(features, -CONTEXT_BOUND, CONTEXT_BOUND).astype(np.float32), steps
