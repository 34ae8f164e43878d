"""Validated config -> networkx forest, with errors that name the YAML path of the culprit."""

from __future__ import annotations

from typing import Any

import networkx as nx

from rein2_tiers import registry
from rein2_tiers.config.references import REFERENCE_SCORES
from rein2_tiers.config.schema import HierarchyConfig, RunConfig
from rein2_tiers.errors import ConfigError, one_line
from rein2_tiers.hierarchy.query import learning_nodes


def build_graph(cfg: RunConfig | HierarchyConfig) -> nx.DiGraph:
    """Build and validate the hierarchy graph.

    Node attribute ``config`` holds the NodeConfig and ``path`` its YAML path; edge
    attribute ``config`` holds the EdgeConfig, ``order`` its position in the config.
    """
    hierarchy = cfg.hierarchy if isinstance(cfg, RunConfig) else cfg
    graph: nx.DiGraph[str] = nx.DiGraph()
    for i, node in enumerate(hierarchy.nodes):
        path = f"hierarchy.nodes[{i}]"
        if node.id in graph:
            raise ConfigError(f"{path}.id", f"duplicate node id {node.id!r}")
        if not registry.is_registered("algorithm", node.learner.algo):
            known = ", ".join(registry.names("algorithm"))
            raise ConfigError(
                f"{path}.learner.algo", f"unknown algorithm {node.learner.algo!r}; known: {known}"
            )
        graph.add_node(node.id, config=node, path=path)
    for j, edge in enumerate(hierarchy.edges):
        path = f"hierarchy.edges[{j}]"
        for end in ("parent", "child"):
            if getattr(edge, end) not in graph:
                raise ConfigError(f"{path}.{end}", f"unknown node {getattr(edge, end)!r}")
        if edge.parent == edge.child:
            raise ConfigError(path, f"node {edge.parent!r} cannot be its own parent")
        if graph.has_edge(edge.parent, edge.child):
            raise ConfigError(path, f"duplicate edge {edge.parent!r} -> {edge.child!r}")
        if graph.in_degree(edge.child) > 0:
            first = next(iter(graph.predecessors(edge.child)))
            raise ConfigError(
                f"{path}.child", f"node {edge.child!r} already has parent {first!r}; a node has at most one"
            )
        if not registry.is_registered("strategy", edge.strategy.name):
            known = ", ".join(registry.names("strategy"))
            raise ConfigError(
                f"{path}.strategy.name", f"unknown strategy {edge.strategy.name!r}; known: {known}"
            )
        graph.add_edge(edge.parent, edge.child, config=edge, path=path, order=j)
    _check_acyclic(graph)
    for node_id in graph.nodes:
        _check_node(graph, node_id)
    meta_learners = [n for n in graph.nodes if graph.out_degree(n) > 0]
    if isinstance(cfg, RunConfig) and cfg.train.n_envs > 1 and len(meta_learners) > 1:
        raise ConfigError("train.n_envs", "n_envs > 1 needs two tiers (one meta-learner, only leaves below)")
    if isinstance(cfg, RunConfig):
        _check_frozen(graph, cfg.train.frozen)
    for meta in meta_learners:
        if graph.nodes[meta]["config"].context is not None:
            _check_context(graph, meta, meta_learners, cfg.train.n_envs if isinstance(cfg, RunConfig) else 1)
    if isinstance(cfg, RunConfig) and not registry.is_registered("backend", cfg.evaluation.backend):
        known = ", ".join(registry.names("backend"))
        raise ConfigError("evaluation.backend", f"unknown backend {cfg.evaluation.backend!r}; known: {known}")
    return graph


def _check_frozen(graph: nx.DiGraph, frozen: list[str]) -> None:
    """``train.frozen`` names factory agents, and leaves at least one agent that learns."""
    agents = learning_nodes(graph)
    unknown = [n for n in frozen if n not in agents]
    if unknown:
        raise ConfigError("train.frozen", f"{unknown} are not agents of the factory; agents: {agents}")
    if frozen and set(agents) <= set(frozen):
        raise ConfigError("train.frozen", f"every agent ({agents}) is frozen: nothing would learn")


def _check_context(graph: nx.DiGraph, node: str, meta_learners: list[str], n_envs: int) -> None:
    """A conditioned top: the only meta-learner, over one leaf of a task family, members of that family."""
    from rein2_tiers.inner.families import family_of, resolve_member

    cfg, path = graph.nodes[node]["config"], f"{graph.nodes[node]['path']}.context"
    kids = list(graph.successors(node))
    if len(meta_learners) != 1 or len(kids) != 1 or graph.out_degree(kids[0]) > 0:
        raise ConfigError(path, "a conditioned top is the only meta-learner, over exactly one leaf")
    if n_envs != 1:
        raise ConfigError("train.n_envs", "a conditioned top's copies are its members: n_envs must be 1")
    leaf = graph.nodes[kids[0]]["config"]
    try:
        family = family_of(leaf.env.id)
    except ConfigError as err:
        raise ConfigError(path, err.message) from None
    for i, member in enumerate(cfg.context.members):
        kwargs = resolve_member(family, member, f"{path}.members[{i}]")
        _check_env_make(family.env_id, kwargs, f"{path}.members[{i}]")


def _check_acyclic(graph: nx.DiGraph) -> None:
    try:
        cycle = nx.find_cycle(graph)
    except nx.NetworkXNoCycle:
        return
    names = " -> ".join([u for u, _ in cycle] + [cycle[0][0]])
    raise ConfigError(graph.edges[cycle[-1]]["path"], f"the hierarchy has a cycle: {names}")


def _check_node(graph: nx.DiGraph, node: str) -> None:
    cfg, path = graph.nodes[node]["config"], graph.nodes[node]["path"]
    leaf = graph.out_degree(node) == 0
    if leaf and cfg.env is None:
        raise ConfigError(f"{path}.env", f"leaf {node!r} needs an env (it has no children to act on)")
    if not leaf and cfg.env is not None:
        raise ConfigError(f"{path}.env", f"node {node!r} has children, so it cannot have an env")
    if not leaf and cfg.reference is not None:
        raise ConfigError(f"{path}.reference", "reference scores belong to leaves")
    if leaf:
        _check_env_id(cfg.env.id, f"{path}.env.id")
        _check_env_make(cfg.env.id, cfg.env.kwargs, f"{path}.env")
    if graph.in_degree(node) == 0 and leaf:
        raise ConfigError(path, f"node {node!r} has neither parent nor children")
    weights = cfg.outer.child_weights
    if weights is not None:
        unknown = sorted(set(weights) - set(graph.successors(node)))
        if unknown:
            raise ConfigError(f"{path}.outer.child_weights", f"{unknown} are not children of {node!r}")
    if cfg.outer.aggregate == "weighted" and weights is None:
        raise ConfigError(f"{path}.outer.child_weights", "aggregate: weighted needs child_weights")
    if not leaf and cfg.outer.normalize:
        for child in graph.successors(node):
            _check_reference(graph, node, child)


def _check_reference(graph: nx.DiGraph, node: str, leaf: str) -> None:
    """``normalize: true`` needs (random, solved) scores for each leaf child; never skip it silently."""
    leaf_cfg = graph.nodes[leaf]["config"]
    if graph.out_degree(leaf) > 0 or leaf_cfg.reference is not None or leaf_cfg.env is None:
        return
    if leaf_cfg.env.id not in REFERENCE_SCORES:
        raise ConfigError(
            f"{graph.nodes[leaf]['path']}.reference",
            f"{graph.nodes[node]['path']}.outer.normalize is true but {leaf_cfg.env.id!r} has no built-in "
            f"reference scores (built-in: {', '.join(REFERENCE_SCORES)}); "
            "give reference: {random: ..., solved: ...}",
        )


def _check_env_id(env_id: str, path: str) -> None:
    import gymnasium as gym

    try:
        gym.spec(env_id)
    except gym.error.Error as err:
        raise ConfigError(path, f"unknown gymnasium env {env_id!r} ({err})") from None


def _check_env_make(env_id: str, kwargs: dict[str, Any], path: str) -> None:
    """Make the env once: wrong ``kwargs`` or a missing optional dependency is a config error here."""
    import gymnasium as gym

    try:
        gym.make(env_id, **kwargs).close()
    except (gym.error.Error, TypeError, ValueError, ImportError) as err:
        where = f"{path}.kwargs" if kwargs and not isinstance(err, gym.error.DependencyNotInstalled) else path
        raise ConfigError(where, one_line(f"gymnasium cannot make {env_id!r}: {err}")) from None
