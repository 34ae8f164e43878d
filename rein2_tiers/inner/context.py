"""What a conditioned top observes of one child's task: its descriptor, or a probe of its env.

Two settings (docs/guide/generate.md, "What a conditioned top is"); the family (``inner.families``, looked up
by the leaf's env id) supplies the descriptor and the probe's scales:

- ``descriptor`` (privileged, as hypernetwork zero-shot work): the task's env kwargs as a
  fixed-length vector (CartPole: ``force_sign`` and the four ``obs_signs`` (+-1), then each
  physics constant as ``log(value / CartPole-v1's)``; ``inner.family.task_descriptor``).
- ``probe`` (no descriptor: only what the hierarchy itself sees, as context-based meta-RL): one
  fixed open-loop episode on the child's env, the last action for ``k`` steps then the first
  (CartPole: push right, then left; Acrobot: torque +1, then -1); the features are the two
  observation changes, each divided by its magnitude on the family's default member, so they read
  about +-1. With flipped signs they flip: on CartPole the feature of dimension ``i`` is
  ``force_sign * obs_sign_i`` times a physics-dependent magnitude, the very product that the
  ideal linear weights carry. Its steps are inner steps, charged to whoever asks.
- ``probe_sign``: the same probe episode, only the signs of its features (+-1): the task's
  sign pattern up to the mirror symmetry, with the physics magnitudes dropped.
- ``probe_equivariant``: the same probe episode read twice: the family's sign reader
  (``TaskFamily.read_signs``) names the task's effective sign per observation dimension, which the
  leaf's first layer takes (an agent for the unflipped task, seen through the flips), and the top
  observes only the features' magnitudes, the physics. A sign pattern no training member had is
  then handled by construction, not by generalisation.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import gymnasium as gym
import numpy as np

from rein2_tiers.errors import ConfigError
from rein2_tiers.inner.batch import make_episode_batch
from rein2_tiers.inner.families import CARTPOLE, check_kwargs, family_of

ContextMode = Literal["descriptor", "probe", "probe_sign", "probe_equivariant"]
CONTEXT_MODES: tuple[str, ...] = ("descriptor", "probe", "probe_sign", "probe_equivariant")
DESCRIPTOR_SIZE = CARTPOLE.descriptor_size
"""CartPole's descriptor length (``context_size`` gives any family's)."""
PROBE_STEPS = 5
PROBE_SIZE = CARTPOLE.probe_scale.size
"""CartPole's probe length: two phases x four observation dimensions."""
CONTEXT_BOUND = 5.0
"""Both contexts are clipped to +-this (the observation Box of the conditioned top)."""
DEFAULT_ENV = CARTPOLE.env_id


def context_size(mode: str, env_id: str = DEFAULT_ENV) -> int:
    """The length of one child's context vector on the family of ``env_id``."""
    if mode == "descriptor":
        return family_of(env_id).descriptor_size
    if mode in ("probe", "probe_sign", "probe_equivariant"):
        return int(family_of(env_id).probe_scale.size)
    raise ConfigError("context", f"unknown context {mode!r}; known: {', '.join(CONTEXT_MODES)}")


def descriptor(kwargs: Mapping[str, Any], env_id: str = DEFAULT_ENV) -> np.ndarray:
    """The privileged descriptor of a task of ``env_id``'s family, clipped."""
    family = family_of(env_id)
    check_kwargs(family, kwargs)
    return np.clip(family.descriptor(dict(kwargs)), -CONTEXT_BOUND, CONTEXT_BOUND)


def probe_episode(
    env_id: str, kwargs: Mapping[str, Any], seed: int, k: int = PROBE_STEPS
) -> tuple[np.ndarray, int]:
    """The probe's observations, (2k + 1, obs dims), and the inner steps the episode took.

    The episode starts from ``reset(seed=seed)``, pushes with the last action for ``k`` steps, then
    with the first; if it ends early, the last observation stands for the rest (a task whose pole
    falls in ``2k`` pushes reads as saturated features).
    """
    batch = make_episode_batch(env_id, dict(kwargs), 1)
    try:
        space = batch.action_space
        assert isinstance(space, gym.spaces.Discrete)
        high, low = int(space.n) - 1, 0
        obs = [batch.reset([seed])[0].astype(np.float64)]
        steps = 0
        for t in range(2 * k):
            if batch.active.size == 0:
                obs.append(obs[-1])
                continue
            o, _, _ = batch.step(np.array([high if t < k else low]))
            steps += 1
            obs.append(o[0].astype(np.float64) if o.shape[0] else obs[-1])
    finally:
        batch.close()
    return np.array(obs), steps


def probe_features(env_id: str, obs: np.ndarray, k: int) -> np.ndarray:
    """The two phases' observation changes over the family's scales, clipped (float32)."""
    first, second = obs[k] - obs[0], obs[2 * k] - obs[k]
    features = np.concatenate([first, second]) / family_of(env_id).probe_scale
    return np.clip(features, -CONTEXT_BOUND, CONTEXT_BOUND).astype(np.float32)


def probe(env_id: str, kwargs: Mapping[str, Any], seed: int, k: int = PROBE_STEPS) -> tuple[np.ndarray, int]:
    """The probe features of one task and the inner steps the probe episode took."""
    obs, steps = probe_episode(env_id, kwargs, seed, k)
    return probe_features(env_id, obs, k), steps


def probe_signs(
    env_id: str, kwargs: Mapping[str, Any], seed: int, k: int = PROBE_STEPS
) -> tuple[np.ndarray, np.ndarray, int]:
    """``probe_equivariant``: the probe's feature magnitudes, the task's sign pattern read from the
    same episode (one +-1 per observation dimension), and the episode's inner steps."""
    reader = family_of(env_id).read_signs
    if reader is None:
        raise ConfigError("context.mode", f"{env_id} has no sign reading: probe_equivariant needs one")
    obs, steps = probe_episode(env_id, kwargs, seed, k)
    return np.abs(probe_features(env_id, obs, k)), reader(obs, k), steps


__all__ = [
    "CONTEXT_BOUND",
    "CONTEXT_MODES",
    "DEFAULT_ENV",
    "DESCRIPTOR_SIZE",
    "PROBE_SIZE",
    "PROBE_STEPS",
    "ContextMode",
    "context_size",
    "descriptor",
    "probe",
    "probe_episode",
    "probe_features",
    "probe_signs",
]
