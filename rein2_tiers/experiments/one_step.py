"""A one-step episode for a top with nothing to observe: its every action is written and scored at once.

The experiments' tops that act on no state (the behaviour writer's, the third tier over family tops)
are SB3 learners on such an env: each episode is one write, its return that write's score.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

NOTHING = np.zeros(1, np.float32)
"""The observation of every step."""


class OneStepEnv(gym.Env[np.ndarray, np.ndarray]):
    """The observation is always :data:`NOTHING`; a subclass sets ``action_space`` and scores ``step``."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        return NOTHING.copy(), {}
