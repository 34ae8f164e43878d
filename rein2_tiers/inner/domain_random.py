"""Domain randomisation over a family's members: one gymnasium env that draws a member per episode.

The single-agent peer of a factory: a policy trained on this env (e.g. SB3 PPO) sees the training
members mixed, episode by episode, and must act well on all of them with one set of weights.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from rein2_tiers.inner.family import CARTPOLE_FAMILY_ID


class FamilyMixtureEnv(gym.Env[np.ndarray, int]):
    """A family env (``CartPoleFamily-v0`` unless ``env_id`` says otherwise, e.g. ``AcrobotFamily-v0``)
    whose member (env kwargs) is drawn uniformly at every ``reset``.

    The draw uses the env's own ``np_random`` (seeded by ``reset(seed=...)``), then the chosen
    member's env is reset from the same generator, so a seeded run is reproducible. Each member
    is a ``gymnasium.make`` env (its 500-step limit included); ``info["member"]`` names the draw.
    """

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012 (gymnasium declares it per instance)

    def __init__(self, members: Sequence[dict[str, Any]], env_id: str = CARTPOLE_FAMILY_ID) -> None:
        if not members:
            raise ValueError("FamilyMixtureEnv needs at least one member")
        self.members = [dict(kw) for kw in members]
        self._envs = [gym.make(env_id, **kw) for kw in self.members]
        self.observation_space = self._envs[0].observation_space
        self.action_space = self._envs[0].action_space
        for env in self._envs[1:]:
            if env.observation_space != self.observation_space or env.action_space != self.action_space:
                raise ValueError("FamilyMixtureEnv members must share their spaces")
        self._current = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._current = int(self.np_random.integers(len(self._envs)))
        member_seed = int(self.np_random.integers(2**31 - 1))
        obs, info = self._envs[self._current].reset(seed=member_seed, options=options)
        return obs, {**info, "member": self._current}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self._envs[self._current].step(action)
        return obs, float(reward), terminated, truncated, {**info, "member": self._current}

    def close(self) -> None:
        for env in self._envs:
            env.close()
