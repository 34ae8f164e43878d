"""A single-agent gymnasium view of the factory, so each node trains with its own SB3 algorithm.

While one agent trains, every other agent acts with its current deterministic policy;
this is what lets PPO at one node and A2C at another share one FactoryEnv. A single-agent
hierarchy needs no such view: it trains directly on its ``OuterEnv``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from rein2_tiers.envs.factory import FactoryEnv

Policy = Callable[[np.ndarray], np.ndarray]


class AgentEnv(gym.Env[np.ndarray, np.ndarray]):
    """The factory as seen by ``agent``.

    ``reset()`` *joins* the factory's running episode when there is one (the other agents
    moved it on while this one was not training) and resets the factory only when no
    episode is running: SB3 resets its env at the start of every ``learn`` call on a fresh
    ``set_env``, and a real reset would cut the running outer episode short and replay the
    evaluation seeds of ``reset(seed)``.

    ``info["nodes"]`` holds, per meta-learner node of the factory, its ``reward`` and its outer
    env's info for this step, so one recorder reads the two-tier env, ``OuterVecEnv`` and the
    factory alike.
    """

    # Not a ClassVar (RUF012's advice): gymnasium's ``Env`` declares ``metadata`` as an instance
    # variable, which mypy will not let a ClassVar override. It stays on the class, as in
    # gymnasium's own envs, so it can be read without an instance.
    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012

    def __init__(self, factory: FactoryEnv, agent: str, policies: dict[str, Policy]) -> None:
        self.factory = factory
        self.agent = agent
        self.policies = policies
        self.observation_space = factory.observation_space(agent)
        self.action_space = factory.action_space(agent)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        if self.factory.agents:  # an episode is running: join it
            return self.factory.observe(self.agent).copy(), {}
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
        a = self.agent
        info = dict(infos[a])
        info["nodes"] = self.factory.node_infos()
        return obs[a], float(rewards[a]), bool(terms[a]), bool(truncs[a]), info
