"""The memory a run will need, estimated from its config alone, before anything is allocated.

Every size a config sets is bounded on its own (``net_arch``, ``n_steps``, ``buffer_size`` ...), but
their product is what fills the memory: a chain of meta-learners multiplies the action sizes tier
by tier (each parent writes a fraction of a child whose network grows with its own action), a
``full`` strategy over a wide leaf gives its parent millions of inputs and outputs, a large replay
or rollout buffer holds a copy of them per row. :func:`check_memory` adds up, node by node from
the leaves up, the parameters (with gradients and Adam's two moments for the learning nodes), the
replay and rollout buffers, the weight copies of the outer envs and evaluations, and refuses a
total above ``train.memory_limit_gb`` with the estimate, its largest part and the limit.

The counts follow SB3's default networks (DQN / PPO / A2C ``[64, 64]``, SAC ``[256, 256]``,
TD3 / DDPG ``[400, 300]``) and its buffers' layouts; an estimate, meant to be within a small
factor, not exact (``tests/test_memory_estimate.py`` compares it with built models).
"""

from __future__ import annotations

import inspect
import itertools
import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import networkx as nx

from rein2_tiers import registry
from rein2_tiers.config import RunConfig
from rein2_tiers.config.schema import LearnerConfig
from rein2_tiers.errors import ConfigError, one_line
from rein2_tiers.hierarchy import children, is_leaf, tiers
from rein2_tiers.learners.validate import check_learner
from rein2_tiers.strategies import make_strategy, strategy_size

FLOAT = 4
"""Bytes of a float32 (SB3's buffers and torch's parameters)."""
TRAINED = 4
"""Copies of each parameter of a learning node: the value, its gradient, Adam's two moments."""
DEFAULT_ARCH = {"SAC": [256, 256], "TD3": [400, 300], "DDPG": [400, 300]}
"""SB3's default hidden layers where they are not ``[64, 64]``."""
BYTES_PER_GB = 1e9


@dataclass(frozen=True)
class Sizes:
    """One node's model: observation and action entries, its acting weights (what a parent writes)."""

    obs: int
    act: int
    weights: int


def _mlp(sizes: list[int]) -> int:
    """Parameters of a fully connected network through ``sizes`` (weights and biases)."""
    return sum(a * b + b for a, b in itertools.pairwise(sizes))


def _defaults(algo_cls: type) -> dict[str, Any]:
    params = inspect.signature(algo_cls.__init__).parameters.values()  # type: ignore[misc]
    return {p.name: p.default for p in params if p.default is not inspect.Parameter.empty}


def _arches(cfg: LearnerConfig, name: str) -> tuple[list[int], list[int]]:
    """(actor / Q-net hidden layers, critic / value hidden layers)."""
    arch: Any = cfg.net_arch
    if arch is None:
        arch = (cfg.kwargs.get("policy_kwargs") or {}).get("net_arch")
    if arch is None:
        arch = DEFAULT_ARCH.get(name, [64, 64])
    if isinstance(arch, dict):
        actor: list[int] = list(arch["pi"] if "pi" in arch else arch.get("qf") or [])
        critic = arch["vf"] if "vf" in arch else arch["qf"] if "qf" in arch else actor
        return actor, list(critic)
    return list(arch), list(arch)


def _model(cfg: LearnerConfig, obs: int, act: int) -> tuple[int, int, str]:
    """(acting weights, all parameters, algorithm name) of a node's SB3 model."""
    algo_cls = registry.resolve("algorithm", cfg.algo)
    name = getattr(algo_cls, "__name__", cfg.algo).upper()
    actor, critic = _arches(cfg, name)
    if name == "DQN":
        acting = _mlp([obs, *actor, act])
        return acting, 2 * acting, name  # q_net and q_net_target
    if name in ("SAC", "TD3", "DDPG"):
        critics = int((cfg.kwargs.get("policy_kwargs") or {}).get("n_critics", 1 if name == "DDPG" else 2))
        acting = _mlp([obs, *actor, act])
        q_nets = 2 * critics * _mlp([obs + act, *critic, 1])  # critics and their targets
        actor_total = acting + (actor[-1] if actor else obs) * act + act if name == "SAC" else 2 * acting
        return acting, actor_total + q_nets, name
    acting = _mlp([obs, *actor, act])  # PPO, A2C and any other actor-critic: actor, value, log_std
    return acting, acting + _mlp([obs, *critic, 1]) + act, name


def _buffers(cfg: LearnerConfig, name: str, sizes: Sizes, n_envs: int, leaf: bool, store_act: int) -> float:
    """Bytes of the node's replay or rollout buffer (and a PPO minibatch's activations)."""
    algo_cls = registry.resolve("algorithm", cfg.algo)
    settings = {**_defaults(algo_cls), **cfg.kwargs}
    if "buffer_size" in settings:
        rows = int(cfg.kwargs.get("buffer_size", 1 if leaf else settings["buffer_size"]))
        copies = 1 if settings.get("optimize_memory_usage") else 2  # obs and next_obs
        act_bytes = 8 if name == "DQN" else FLOAT  # a Discrete action is stored as int64
        return float(rows * (copies * sizes.obs * FLOAT + store_act * act_bytes + 3 * FLOAT))
    if "n_steps" in settings:
        rows = int(settings["n_steps"]) * n_envs
        batch = int(settings.get("batch_size") or rows)
        rollout = rows * (sizes.obs + sizes.act + 6) * FLOAT  # + rewards, returns, values, ...
        return float(rollout + 3 * min(batch, rows) * (sizes.obs + sizes.act) * FLOAT)
    return 0.0


def estimate_memory(cfg: RunConfig, graph: nx.DiGraph) -> list[tuple[str, float]]:
    """(what, bytes) per part of the run, largest first; the sum is the run's estimate."""
    parts: list[tuple[str, float]] = []
    sizes: dict[str, Sizes] = {}
    for level in tiers(graph):
        for node in level:
            node_cfg, path = graph.nodes[node]["config"], graph.nodes[node]["path"]
            check_learner(node_cfg.learner, f"{path}.learner")  # each setting in its range first
            leaf = is_leaf(graph, node)
            n_envs = 1 if leaf else cfg.train.n_envs
            if leaf:
                obs, act, store, _ = _env_sizes(node_cfg.env, path)
            else:
                obs, act, store, _ = _outer_sizes(graph, node, sizes)
            acting, total, name = _model(node_cfg.learner, obs, act)
            sizes[node] = Sizes(obs, act, acting)
            parts.append((f"{path} ({node}) {name} parameters", total * FLOAT * (1 if leaf else TRAINED)))
            buffer = _buffers(node_cfg.learner, name, sizes[node], n_envs, leaf, store)
            parts.append((f"{path} ({node}) {name} replay/rollout buffer", buffer))
            if not leaf:  # the outer envs' weight copies, the evaluations' and the trackers' agents
                child_weights = sum(sizes[c].weights for c in children(graph, node))
                copies = (act * 6 + obs * 2) * n_envs + child_weights * (n_envs + 3)
                parts.append((f"{path} ({node}) outer env and evaluation copies", float(copies * FLOAT)))
    return sorted(parts, key=lambda part: -part[1])


def _env_sizes(env_cfg: Any, path: str) -> tuple[int, int, int, bool]:
    """(observation entries, action outputs, stored action entries, discrete) of a leaf's env."""
    try:
        env = gym.make(env_cfg.id, **env_cfg.kwargs)
    except Exception as err:  # the build says the same, with the same path
        raise ConfigError(f"{path}.env", one_line(f"gymnasium cannot make {env_cfg.id!r}: {err}")) from None
    try:
        obs = gym.spaces.flatdim(env.observation_space)
        space = env.action_space
        if isinstance(space, gym.spaces.Discrete):
            return obs, int(space.n), 1, True
        act = int(math.prod(space.shape or (1,)))
        return obs, act, act, False
    finally:
        env.close()


def _outer_sizes(graph: nx.DiGraph, node: str, sizes: dict[str, Sizes]) -> tuple[int, int, int, bool]:
    """(observation, action, stored action, discrete) of a meta-learner's outer env."""
    outer = graph.nodes[node]["config"].outer
    ks = []
    for child in children(graph, node):
        strategy = graph.edges[node, child]["config"].strategy
        try:
            ks.append(
                strategy_size(
                    make_strategy(strategy.name), sizes[child].weights, strategy.fraction, strategy.size
                )
            )
        except ValueError:  # a size above the child's weights: the build says so, with its path
            ks.append(sizes[child].weights)
    act = max(ks) if outer.shared_action else sum(ks)
    obs = {"zeros": 1, "state": act + len(ks)}.get(outer.observation, sum(ks))
    return obs, act, act, False


def check_memory(cfg: RunConfig, graph: nx.DiGraph) -> None:
    """Refuse a run estimated above ``train.memory_limit_gb``: the estimate, its largest part, the limit."""
    parts = estimate_memory(cfg, graph)
    total = sum(size for _, size in parts) / BYTES_PER_GB
    limit = cfg.train.memory_limit_gb
    if total > limit:
        what, size = parts[0]
        raise ConfigError(
            "train.memory_limit_gb",
            f"the run needs about {total:,.3g} GB of memory, above the limit of {limit:g} GB "
            f"(largest part: {what}, {size / BYTES_PER_GB:,.3g} GB); make the hierarchy smaller, "
            "or raise train.memory_limit_gb if this machine has the memory",
        )
