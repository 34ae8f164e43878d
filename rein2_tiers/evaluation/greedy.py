"""Greedy episodes of any batched policy ``act(obs[k, d]) -> actions[k]``, and the confirmation seeds.

The backends score weight vectors of an acting network; a race also scores policies that are
no weight vector (an SB3 model behind its ``VecNormalize``). :func:`play` runs such a policy's
episodes through the same episode batches (:func:`~rein2_tiers.inner.batch.make_episode_batch`:
numpy physics bit-identical to ``gymnasium.make(env_id, **kwargs)``, a gymnasium fallback for any
other env). A confirmed solver's 100 episodes come from :data:`CONFIRM_SEEDS`, a range no training
evaluation draws from.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from rein2_tiers.inner.batch import make_episode_batch

CONFIRM_EPISODES = 100
"""Fresh episodes that confirm a solver."""
CONFIRM_SEEDS = (2**30 + 2**29, 2**31 - 1)
"""The episode-seed range of confirmations (disjoint from every screening and checkpoint range)."""

Policy = Callable[[np.ndarray], np.ndarray]


def play(
    act: Policy, env_id: str, kwargs: Mapping[str, Any], seeds: Sequence[int] | np.ndarray
) -> tuple[np.ndarray, int]:
    """One episode per seed, all stepped together: per-episode returns and the env steps they cost."""
    batch = make_episode_batch(env_id, dict(kwargs), len(seeds))
    try:
        obs = batch.reset([int(s) for s in seeds])
        discrete = isinstance(batch.action_space, spaces.Discrete)
        returns = np.zeros(len(seeds))
        steps = 0
        while batch.active.size:
            idx = batch.active
            actions = np.asarray(act(obs))
            obs, rewards, _ = batch.step(actions.reshape(-1).astype(np.int64) if discrete else actions)
            returns[idx] += rewards
            steps += len(idx)
        return returns, steps
    finally:
        batch.close()
