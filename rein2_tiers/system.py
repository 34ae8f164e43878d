"""Config -> live hierarchy: learners built bottom-up, one outer env per meta-learner.

A leaf's SB3 model is built on its gymnasium env; a meta-learner's on its own outer env
(or ``train.n_envs`` copies of it, an ``OuterVecEnv``), whose spaces follow from its
children's weight subsets. Seeds for models and subsets are derived from the run seed and
the node/edge names, so adding a node changes no other seed.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import gymnasium as gym
import networkx as nx
import numpy as np

from rein2_tiers.config.schema import RunConfig
from rein2_tiers.envs.children import REFERENCE_SCORES, Child, LeafChild, MetaChild
from rein2_tiers.envs.outer import OuterEnv
from rein2_tiers.envs.outer_vec import OuterVecEnv
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import Backend, make_backend
from rein2_tiers.hierarchy import build_graph, children, is_leaf, leaves, tiers
from rein2_tiers.learners.sb3 import SB3Learner, build_model
from rein2_tiers.strategies import make_strategy, subset_size

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm


def derived_seed(seed: int, *names: str) -> int:
    """A stable 31-bit seed for one named part of the run."""
    key = [zlib.crc32(n.encode()) for n in names]
    return int(np.random.SeedSequence([seed, *key]).generate_state(1)[0] >> 1)


@dataclass
class System:
    """The live hierarchy of one run."""

    cfg: RunConfig
    graph: nx.DiGraph
    backend: Backend
    learners: dict[str, SB3Learner] = field(default_factory=dict)
    outer_envs: dict[str, OuterEnv] = field(default_factory=dict)
    subsets: dict[tuple[str, str], np.ndarray] = field(default_factory=dict)

    def close(self) -> None:
        self.backend.close()


def make_system_backend(cfg: RunConfig) -> Backend:
    kwargs = {}
    if cfg.evaluation.backend == "ray":
        kwargs = {"address": cfg.evaluation.address, "num_workers": cfg.evaluation.num_workers}
    return make_backend(cfg.evaluation.backend, **kwargs)


def build_system(cfg: RunConfig, backend: Backend | None = None, *, live_children: bool = False) -> System:
    """Build every learner and outer env of the hierarchy.

    ``live_children``: meta-learner children that are trainable keep their weights in their
    SB3 model (the factory); otherwise each parent's child holds a copy of the weights.
    """
    graph = build_graph(cfg)
    system = System(cfg, graph, backend or make_system_backend(cfg))
    for level in tiers(graph):
        for node in level:
            node_cfg = graph.nodes[node]["config"]
            seed = derived_seed(cfg.seed, "model", node)
            if is_leaf(graph, node):
                env: gym.Env = gym.make(node_cfg.env.id, **node_cfg.env.kwargs)
            else:
                env = OuterEnv(
                    node,
                    [_child(system, node, c, live_children) for c in children(graph, node)],
                    node_cfg.outer,
                    system.backend,
                    cfg.evaluation.episodes,
                )
                system.outer_envs[node] = env
            system.learners[node] = SB3Learner(_build_model(graph, node, _model_env(system, env), seed))
    return system


def _model_env(system: System, env: gym.Env) -> gym.Env | OuterVecEnv:
    """What a node's SB3 model steps: its env, or for a meta-learner ``train.n_envs`` copies of it."""
    n_envs = system.cfg.train.n_envs
    if n_envs == 1 or not isinstance(env, OuterEnv):
        return env
    if len(system.graph) - len(leaves(system.graph)) > 1:
        raise ConfigError("train.n_envs", "n_envs > 1 needs two tiers (one meta-learner, only leaves below)")
    return OuterVecEnv.copies(env, n_envs)


def _build_model(graph: nx.DiGraph, node: str, env: gym.Env | OuterVecEnv, seed: int) -> BaseAlgorithm:
    """The node's SB3 model; an algorithm that cannot act in the env's action space is a config error.

    SB3 only asserts the space deep in its constructor; meta-learners always act in a Box
    (weights), so e.g. a DQN meta-learner or a SAC leaf on CartPole must be caught here with
    the YAML path, not as a traceback.
    """
    cfg = graph.nodes[node]["config"]
    try:
        return build_model(
            cfg.learner, env, seed, leaf=is_leaf(graph, node), path=f"{graph.nodes[node]['path']}.learner"
        )
    except AssertionError as err:
        if "action space" not in str(err):
            raise
        what = f"the env {cfg.env.id!r}" if cfg.env is not None else "its outer env (it writes weights)"
        raise ConfigError(
            f"{graph.nodes[node]['path']}.learner.algo",
            f"{cfg.learner.algo} cannot act in {what}, whose action space is {env.action_space}",
        ) from None


def _child(system: System, node: str, child: str, live: bool) -> Child:
    graph, cfg = system.graph, system.cfg
    edge = graph.edges[node, child]
    learner = system.learners[child]
    strategy = edge["config"].strategy
    try:
        k = subset_size(learner.n_weights, strategy.fraction, strategy.size)
    except ValueError as err:
        raise ConfigError(f"{edge['path']}.strategy.size", f"{err} ({child!r})") from None
    rng = np.random.default_rng(derived_seed(cfg.seed, "subset", node, child))
    indices = make_strategy(strategy.name).select(learner.spec.tensor_sizes, k, rng)
    system.subsets[(node, child)] = indices
    child_cfg = graph.nodes[child]["config"]
    weights = learner.get_flat()
    if is_leaf(graph, child):
        _check_reference(system, node, child)
        return LeafChild(child, child_cfg.env, learner.spec, weights, indices, child_cfg.reference)
    trainable = live and child_cfg.trainable
    return MetaChild(
        child,
        learner.spec,
        system.outer_envs[child],
        indices,
        own_weights=None if trainable else weights,
        learner=learner if trainable else None,
    )


def _check_reference(system: System, node: str, leaf: str) -> None:
    """``normalize: true`` needs (random, solved) scores for each leaf child; never skip it silently."""
    graph = system.graph
    leaf_cfg = graph.nodes[leaf]["config"]
    if not graph.nodes[node]["config"].outer.normalize or leaf_cfg.reference is not None:
        return
    if leaf_cfg.env.id not in REFERENCE_SCORES:
        raise ConfigError(
            f"{graph.nodes[leaf]['path']}.reference",
            f"{graph.nodes[node]['path']}.outer.normalize is true but {leaf_cfg.env.id!r} has no built-in "
            f"reference scores (built-in: {', '.join(REFERENCE_SCORES)}); "
            "give reference: {random: ..., solved: ...}",
        )
