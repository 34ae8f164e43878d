"""The whole hierarchy as one PettingZoo ``ParallelEnv`` (the paper's proposed "factory").

Agents are the learning nodes (every root, and every middle node with ``trainable: true``).
One ``step`` walks the tiers bottom-up: each meta-learner acts (an agent with the action it
was given; a non-trainable node with its own generated weights), writes its children and
scores them. A leaf is scored at once with its new weights; a meta-learner child's score is
the reward it earned this step, with the weights it had before its parent's write, so a
parent's write takes effect at the child's next action. All outer envs share the reset seed,
so every generated agent of one meta-step faces the same evaluation episodes.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import networkx as nx
import numpy as np
from pettingzoo import ParallelEnv

from rein2_tiers.envs.children import MetaChild
from rein2_tiers.envs.outer import OuterEnv
from rein2_tiers.evaluation.base import Backend
from rein2_tiers.hierarchy import children, learning_nodes, parent, roots, tiers


class FactoryEnv(ParallelEnv):
    """One agent per learning node; spaces and rewards are those of the node's outer env.

    ``infos[agent]`` holds ``scores`` (its children's raw scores), ``inner_steps`` (the
    inner-environment steps of the node's whole subtree this step) and ``child_steps`` (the
    same per child). Every node's latest reward is in ``self.last_rewards``, the total inner
    steps of a step in ``self.last_inner_steps``; ``num_steps`` counts factory steps over the
    run, ``episode_steps`` those of the running episode.

    The episode ends (every agent truncated) when the first root reaches its ``outer.horizon``,
    so with several roots the shortest root horizon is the factory's; a middle node's horizon
    matters only when it is scored on its own by a rollout (out of the factory: ``envs/outer.py``).

    Built from the graph, one outer env per meta-learner node and the backend that scores the
    leaves (``rein2_tiers.parallel_env(config)`` wires them from a config). ``state()`` is the
    agents' observations concatenated (``state_space`` bounds it); ``get_state()`` /
    ``set_state()`` capture what changes between steps, for checkpoints.
    """

    # Not a ClassVar (RUF012's advice): PettingZoo's ``ParallelEnv`` declares ``metadata`` as an instance
    # variable, which mypy will not let a ClassVar override. It stays on the class, as in
    # PettingZoo's own envs, so it can be read without an instance.
    metadata: dict[str, Any] = {"name": "rein2_factory_v0", "render_modes": []}  # noqa: RUF012
    render_mode: str | None = None  # nothing to render; PettingZoo's wrappers read it

    def __init__(self, graph: nx.DiGraph, outer_envs: Mapping[str, OuterEnv], backend: Backend) -> None:
        self.graph = graph
        self.outer_envs = dict(outer_envs)
        self.backend = backend
        self.possible_agents = learning_nodes(graph)
        self.agents: list[str] = []
        self.observation_spaces = {a: self.outer_envs[a].observation_space for a in self.possible_agents}
        self.action_spaces = {a: self.outer_envs[a].action_space for a in self.possible_agents}
        self.state_space = _concatenated([self.observation_spaces[a] for a in self.possible_agents])
        # Meta-learners by tier, bottom-up: the order one step walks (fixed, so computed once).
        self._tiers = [[n for n in level if n in self.outer_envs] for level in tiers(graph)[1:]]
        self._order = [n for level in self._tiers for n in level]
        self._roots = roots(graph)
        self._fixed = {  # non-trainable middle nodes, acting with their generated weights
            n: self._meta_child(n) for n in self._order if n not in self.possible_agents
        }
        self._obs: dict[str, np.ndarray] = {}
        self.last_rewards: dict[str, float] = {}
        self.last_steps: dict[str, int] = {}
        self.last_infos: dict[str, dict[str, Any]] = {}
        self.last_inner_steps = 0
        self.num_steps = 0
        self.episode_steps = 0

    def _meta_child(self, node: str) -> MetaChild:
        owner = parent(self.graph, node)
        assert owner is not None
        child = self.outer_envs[owner].children[children(self.graph, owner).index(node)]
        assert isinstance(child, MetaChild)
        return child

    def observation_space(self, agent: str) -> gym.Space:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> gym.Space:
        return self.action_spaces[agent]

    def state(self) -> np.ndarray:
        """The global state: every agent's current observation, concatenated in agent order."""
        return np.concatenate([self._obs[a] for a in self.possible_agents]).astype(np.float32)

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        self.agents = list(self.possible_agents)
        self._obs = {n: self.outer_envs[n].reset(seed=seed)[0] for n in self._order}
        self.episode_steps = 0
        return {a: self._obs[a] for a in self.agents}, {a: {} for a in self.agents}

    def observe(self, node: str) -> np.ndarray:
        return self._obs[node]

    def step(self, actions: dict[str, np.ndarray]) -> tuple[dict, dict, dict, dict, dict]:
        truncated = False
        for meta in self._tiers:
            truncated = self._step_tier(meta, actions) or truncated
        self.num_steps += 1
        self.episode_steps += 1
        self.last_inner_steps = sum(self.last_steps[r] for r in self._roots)
        agents = self.agents
        obs = {a: self._obs[a] for a in agents}
        rewards = {a: self.last_rewards[a] for a in agents}
        terms = dict.fromkeys(agents, False)
        truncs = dict.fromkeys(agents, truncated)
        infos = {a: self._agent_info(a) for a in agents}
        if truncated:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def node_infos(self) -> dict[str, dict[str, Any]]:
        """Every meta-learner's outer-env info of the last step, with its ``reward``: what one
        recorder reads for the whole factory (``info["nodes"]``)."""
        return {
            node: {**self.last_infos[node], "reward": self.last_rewards[node]} for node in self.outer_envs
        }

    def _agent_info(self, agent: str) -> dict[str, Any]:
        info = self.last_infos[agent]
        steps = self.last_steps[agent]
        return {"scores": info["scores"], "inner_steps": steps, "child_steps": info["child_steps"]}

    def _step_tier(self, nodes: list[str], actions: dict[str, np.ndarray]) -> bool:
        """Act, write and score the meta-learners of one tier in one batched evaluation.

        Returns True when a root reached its horizon.
        """
        envs, graph = self.outer_envs, self.graph
        jobs_per_node = [envs[n].prepare(self._action(n, actions)) for n in nodes]
        results = self.backend.evaluate([job for jobs in jobs_per_node for job in jobs])
        start, truncated = 0, False
        for node, jobs in zip(nodes, jobs_per_node, strict=True):
            # Meta children stepped in a lower tier just now: their score is this step's reward.
            meta_children = [c for c in children(graph, node) if c in envs]
            external = {c: (self.last_rewards[c], self.last_steps[c]) for c in meta_children}
            obs, reward, _, trunc, info = envs[node].finish(results[start : start + len(jobs)], external)
            start += len(jobs)
            self._obs[node] = obs
            self.last_rewards[node] = reward
            self.last_steps[node] = int(info["inner_steps"])
            self.last_infos[node] = info
            truncated = truncated or (trunc and node in self._roots)
        return truncated

    def _action(self, node: str, actions: dict[str, np.ndarray]) -> np.ndarray:
        if node in self._fixed:
            return self._fixed[node].act(self._obs[node])
        if node not in actions:
            raise KeyError(f"no action given for agent {node!r}")
        return np.asarray(actions[node], dtype=np.float32)

    def get_state(self) -> dict[str, Any]:
        """What changes between steps: the running episode, latest rewards and every outer env's state."""
        return {
            "agents": list(self.agents),
            "obs": {n: o.copy() for n, o in self._obs.items()},
            "last_rewards": dict(self.last_rewards),
            "last_steps": dict(self.last_steps),
            "num_steps": self.num_steps,
            "episode_steps": self.episode_steps,
            "outer": {n: env.get_state() for n, env in self.outer_envs.items()},
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a :meth:`get_state` result."""
        self.agents = list(state["agents"])
        self._obs = {n: np.asarray(o, np.float32) for n, o in state["obs"].items()}
        self.last_rewards = {n: float(r) for n, r in state["last_rewards"].items()}
        self.last_steps = {n: int(v) for n, v in state["last_steps"].items()}
        self.num_steps = int(state["num_steps"])
        self.episode_steps = int(state["episode_steps"])
        for node, env in self.outer_envs.items():
            env.set_state(state["outer"][node])


def _concatenated(spaces: list[gym.Space]) -> gym.spaces.Box:
    boxes = [s for s in spaces if isinstance(s, gym.spaces.Box)]
    low = np.concatenate([b.low.ravel() for b in boxes]) if boxes else np.zeros(0, np.float32)
    high = np.concatenate([b.high.ravel() for b in boxes]) if boxes else np.zeros(0, np.float32)
    return gym.spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
