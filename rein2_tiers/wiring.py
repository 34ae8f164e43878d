"""Config -> live hierarchy: the one module that wires learners, outer envs, factory and backend.

A leaf's SB3 model is built on its gymnasium env; a meta-learner's on its own outer env
(or ``train.n_envs`` copies of it, an ``OuterVecEnv``), whose spaces follow from its
children's weight subsets. Seeds for models and subsets are derived from the run seed and
the node/edge names, so adding a node changes no other seed.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import gymnasium as gym
import networkx as nx
import numpy as np

from rein2_tiers import registry
from rein2_tiers.config import RunConfig, load_config
from rein2_tiers.config.context import ContextConfig
from rein2_tiers.envs.children import Child, LeafChild, MetaChild
from rein2_tiers.envs.context_vec import ContextVecEnv
from rein2_tiers.envs.factory import FactoryEnv
from rein2_tiers.envs.outer import OuterEnv
from rein2_tiers.envs.outer_vec import OuterVecEnv
from rein2_tiers.errors import ConfigError, one_line
from rein2_tiers.evaluation import Backend, make_backend, screened
from rein2_tiers.evaluation.prefetch import PrefetchBackend
from rein2_tiers.hierarchy import build_graph, children, is_leaf, roots, tiers
from rein2_tiers.inner.families import family_of, resolve_member
from rein2_tiers.learners.sb3 import SB3Learner, build_model
from rein2_tiers.memory import check_memory
from rein2_tiers.strategies import EdgeSubset, edge_subsets, input_scales, make_strategy, strategy_size

if TYPE_CHECKING:
    from pettingzoo import AECEnv
    from stable_baselines3.common.base_class import BaseAlgorithm


def derived_seed(seed: int, *names: str) -> int:
    """A stable 31-bit seed for one named part of the run."""
    key = [zlib.crc32(n.encode()) for n in names]
    return int(np.random.SeedSequence([seed, *key]).generate_state(1)[0] >> 1)


@dataclass
class System:
    """The live hierarchy of one run: graph, learners, outer envs and the backend they share."""

    cfg: RunConfig
    graph: nx.DiGraph
    backend: Backend
    learners: dict[str, SB3Learner] = field(default_factory=dict)
    outer_envs: dict[str, OuterEnv] = field(default_factory=dict)
    subsets: dict[tuple[str, str], EdgeSubset] = field(default_factory=dict)
    owns_backend: bool = True  # False for a backend passed in: whoever made it closes it

    def factory(self) -> FactoryEnv:
        """The whole hierarchy as a PettingZoo ``ParallelEnv`` over these outer envs."""
        return FactoryEnv(self.graph, self.outer_envs, self.backend)

    def close(self) -> None:
        """Close the backend if this system built it; a backend passed in stays usable by its owner."""
        if self.owns_backend:
            self.backend.close()


def make_system_backend(cfg: RunConfig) -> Backend:
    kwargs = {}
    if cfg.evaluation.backend == "ray":
        kwargs = {"address": cfg.evaluation.address, "num_workers": cfg.evaluation.num_workers}
    return make_backend(cfg.evaluation.backend, **kwargs)


def build_system(
    cfg: RunConfig, backend: Backend | None = None, *, live_children: bool = False, prefetch: bool = False
) -> System:
    """Build every learner and outer env of the hierarchy, bottom-up.

    ``live_children``: meta-learner children that are trainable keep their weights in their
    SB3 model (the factory); otherwise each parent's child holds a copy of the weights.
    ``prefetch``: wrap the backend in a :class:`PrefetchBackend` (training: certain re-checks
    run with the screening episodes; the same results).
    """
    graph = build_graph(cfg)
    check_memory(cfg, graph)  # before any learner, buffer or backend is allocated
    owned = backend is None
    backend = backend or make_system_backend(cfg)
    system = System(cfg, graph, PrefetchBackend(backend) if prefetch else backend, owns_backend=owned)
    for level in tiers(graph):
        for node in level:
            node_cfg = graph.nodes[node]["config"]
            seed = derived_seed(cfg.seed, "model", _seed_name(graph, node))
            if is_leaf(graph, node):
                env: gym.Env = gym.make(node_cfg.env.id, **node_cfg.env.kwargs)
            else:
                env = OuterEnv(
                    node,
                    _children(system, node, live_children),
                    node_cfg.outer,
                    system.backend,
                    cfg.evaluation.episodes,
                    cfg.evaluation.batch_rollouts,
                )
                system.outer_envs[node] = env
            system.learners[node] = SB3Learner(_build_model(graph, node, _model_env(system, node, env), seed))
    return system


def _seed_name(graph: nx.DiGraph, node: str) -> str:
    return graph.nodes[node]["config"].seed_name or node


def _model_env(system: System, node: str, env: gym.Env) -> gym.Env | OuterVecEnv | ContextVecEnv:
    """What a node's SB3 model steps: its env, or for a meta-learner ``train.n_envs`` copies of it,
    or for a conditioned top one copy per member seen through the task's context."""
    context = system.graph.nodes[node]["config"].context
    if context is not None and isinstance(env, OuterEnv):
        return _conditioned_env(system, node, env, context)
    n_envs = system.cfg.train.n_envs  # > 1 only in two tiers (build_graph checks it)
    if n_envs == 1 or not isinstance(env, OuterEnv):
        return env
    return OuterVecEnv.copies(env, n_envs)


def _conditioned_env(system: System, node: str, env: OuterEnv, context: ContextConfig) -> ContextVecEnv:
    """``env`` (task 0) and a copy per further member, each copy's leaf on its member's kwargs."""
    (leaf,) = children(system.graph, node)  # build_graph checks: one leaf
    template = system.graph.nodes[leaf]["config"].env
    family = family_of(template.id)
    where = f"{system.graph.nodes[node]['path']}.context.members"
    tasks = [resolve_member(family, m, where) for m in context.members]
    copies = [env, *(env.copy() for _ in tasks[1:])]
    for outer, kwargs in zip(copies, tasks, strict=True):
        child = outer.children[0]
        assert isinstance(child, LeafChild)
        task_env = template.model_copy(update={"kwargs": kwargs})
        child.env = screened(task_env, system.cfg.evaluation)
    own = [kwargs == template.kwargs for kwargs in tasks]
    return ContextVecEnv(
        OuterVecEnv(copies),
        tasks,
        context.mode,
        env_id=family.env_id,
        probe_steps=context.probe_steps,
        own=own,
    )


def _build_model(
    graph: nx.DiGraph, node: str, env: gym.Env | OuterVecEnv | ContextVecEnv, seed: int
) -> BaseAlgorithm:
    """The node's SB3 model; an algorithm that cannot act in the env's action space is a config error.

    Meta-learners always act in a Box (weights), so e.g. a DQN meta-learner or a SAC leaf on
    CartPole is caught here, from the registry's table of action spaces, with the YAML path.
    """
    cfg = graph.nodes[node]["config"]
    supported = registry.action_spaces(cfg.learner.algo)
    if supported is not None and not isinstance(env.action_space, supported):
        what = f"the env {cfg.env.id!r}" if cfg.env is not None else "its outer env (it writes weights)"
        raise ConfigError(
            f"{graph.nodes[node]['path']}.learner.algo",
            f"{cfg.learner.algo} cannot act in {what}, whose action space is {env.action_space}",
        )
    model = build_model(
        cfg.learner, env, seed, leaf=is_leaf(graph, node), path=f"{graph.nodes[node]['path']}.learner"
    )
    if cfg.learner.init_from is not None:
        _init_from(model, cfg.learner.init_from, f"{graph.nodes[node]['path']}.learner.init_from")
    return model


def _init_from(model: BaseAlgorithm, path: str, where: str) -> None:
    """Start from a saved model's network weights (SB3's ``set_parameters``: tensors only, no pickle)."""
    if not Path(path).is_file():
        raise ConfigError(where, f"no such file: {path}")
    try:
        model.set_parameters(path, exact_match=True)
    except Exception as err:  # a foreign zip, other spaces or another algorithm: SB3 says which
        raise ConfigError(where, one_line(f"cannot start from {path}: {err}")) from None


def _children(system: System, node: str, live: bool) -> list[Child]:
    """The children of ``node`` in config order, each owning its edge subset."""
    graph, cfg = system.graph, system.cfg
    names = children(graph, node)
    indices, weights = [], []
    for child in names:
        edge, learner = graph.edges[node, child], system.learners[child]
        strategy_cfg = edge["config"].strategy
        strategy = make_strategy(strategy_cfg.name)
        try:
            k = strategy_size(strategy, learner.n_weights, strategy_cfg.fraction, strategy_cfg.size)
        except ValueError as err:
            raise ConfigError(f"{edge['path']}.strategy.size", f"{err} ({child!r})") from None
        rng = np.random.default_rng(
            derived_seed(cfg.seed, "subset", _seed_name(graph, node), _seed_name(graph, child))
        )
        indices.append(strategy.select(learner.spec.tensor_sizes, k, rng))
        weights.append(learner.get_flat())
    outer = graph.nodes[node]["config"].outer
    if outer.shared_action and len({i.size for i in indices}) > 1:
        sizes = {c: int(i.size) for c, i in zip(names, indices, strict=True)}
        raise ConfigError(
            f"{graph.nodes[node]['path']}.outer.shared_action",
            f"children that share one action need subsets of one size; got {sizes}",
        )
    subsets = edge_subsets(
        indices,
        weights,
        outer.action_mode,
        outer.action_scale,
        shared=outer.shared_action,
        bound=outer.action_bound,
    )
    if outer.scale_by_obs_bounds:
        subsets = [_scaled_by_obs_bounds(system, node, c, s) for c, s in zip(names, subsets, strict=True)]
    out: list[Child] = []
    for child, subset, flat in zip(names, subsets, weights, strict=True):
        system.subsets[(node, child)] = subset
        child_cfg, learner = graph.nodes[child]["config"], system.learners[child]
        if is_leaf(graph, child):
            env = screened(child_cfg.env, cfg.evaluation)
            out.append(LeafChild(child, env, learner.spec, flat, subset, child_cfg.reference))
            continue
        trainable = live and child_cfg.trainable
        out.append(
            MetaChild(
                child,
                learner.spec,
                system.outer_envs[child],
                subset,
                own_weights=None if trainable else flat,
                learner=learner if trainable else None,
            )
        )
    return out


def _scaled_by_obs_bounds(system: System, node: str, child: str, subset: EdgeSubset) -> EdgeSubset:
    """``outer.scale_by_obs_bounds``: the leaf's first-layer weights scaled by its observation bounds."""
    where = f"{system.graph.nodes[node]['path']}.outer.scale_by_obs_bounds"
    if not is_leaf(system.graph, child):
        raise ConfigError(
            where, f"needs leaf children (inner agents with observations); {child!r} is a meta-learner"
        )
    learner = system.learners[child]
    space = learner.model.observation_space
    if not isinstance(space, gym.spaces.Box) or space.shape != (learner.spec.layers[0][0],):
        raise ConfigError(where, f"{child!r} needs a flat Box observation space; got {space}")
    scale = input_scales(subset.indices, learner.spec.layers[0], space.low, space.high, subset.max_scale)
    return replace(subset, scale=scale)


def make_outer_env(
    config: RunConfig | str | Path, node: str | None = None, backend: Backend | None = None
) -> OuterEnv:
    """The outer env of ``node`` (default: the first root) of the hierarchy in ``config``.

    The entry point of ``gymnasium.make("rein2_tiers:Rein2Outer-v0", config=...)``.
    """
    cfg = config if isinstance(config, RunConfig) else load_config(config)
    system = build_system(cfg, backend)
    node = node or roots(system.graph)[0]
    if node not in system.outer_envs:
        raise KeyError(f"node {node!r} is not a meta-learner of this hierarchy")
    return system.outer_envs[node]


def parallel_env(config: RunConfig | str | Path, backend: Backend | None = None) -> FactoryEnv:
    """The hierarchy in ``config`` (a YAML path or a ``RunConfig``) as a PettingZoo ``ParallelEnv``.

    Like a PettingZoo env module's ``parallel_env()``: trainable middle nodes are agents whose
    weights their SB3 model holds, so a parent's write is seen by the agent's own policy.
    """
    cfg = config if isinstance(config, RunConfig) else load_config(config)
    return build_system(cfg, backend, live_children=True).factory()


def env(config: RunConfig | str | Path, backend: Backend | None = None) -> AECEnv:
    """The same hierarchy as a PettingZoo ``AECEnv`` (``parallel_to_aec(parallel_env(config))``)."""
    from pettingzoo.utils.conversions import parallel_to_aec

    return parallel_to_aec(parallel_env(config, backend))
