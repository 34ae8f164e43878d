"""A single-agent gymnasium view of the factory, so each node trains with its own SB3 algorithm.

While one agent trains, every other agent acts with its current deterministic policy;
this is what lets PPO at one node and A2C at another share one FactoryEnv.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from rein2_tiers.envs.factory import FactoryEnv

Policy = Callable[[np.ndarray], np.ndarray]


class AgentEnv(gym.Env[np.ndarray, np.ndarray]):
    """The factory as seen by ``agent``; ``on_step`` observes every factory step."""

    # Not a ClassVar (RUF012's advice): gymnasium's ``Env`` declares ``metadata`` as an instance
    # variable, which mypy will not let a ClassVar override. It stays on the class, as in
    # gymnasium's own envs, so it can be read without an instance.
    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012

    def __init__(
        self,
        factory: FactoryEnv,
        agent: str,
        policies: dict[str, Policy],
        on_step: Callable[[FactoryEnv], None] | None = None,
    ) -> None:
        self.factory = factory
        self.agent = agent
        self.policies = policies
        self.on_step = on_step
        self.observation_space = factory.observation_space(agent)
        self.action_space = factory.action_space(agent)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        obs, infos = self.factory.reset(seed=seed)
        return obs[self.agent], infos[self.agent]

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self.factory.agents:
            self.factory.reset()
        actions = {
            a: (action if a == self.agent else self.policies[a](self.factory.observe(a)))
            for a in self.factory.agents
        }
        obs, rewards, terms, truncs, infos = self.factory.step(actions)
        if self.on_step is not None:
            self.on_step(self.factory)
        a = self.agent
        return obs[a], float(rewards[a]), bool(terms[a]), bool(truncs[a]), infos[a]
