"""Pure functions over the hierarchy graph (edge parent -> child)."""

from __future__ import annotations

import networkx as nx


def children(graph: nx.DiGraph, node: str) -> list[str]:
    """Children in the order their edges appear in the config (the parent's action layout)."""
    return sorted(graph.successors(node), key=lambda c: graph.edges[node, c]["order"])


def parent(graph: nx.DiGraph, node: str) -> str | None:
    preds = list(graph.predecessors(node))
    return preds[0] if preds else None


def is_leaf(graph: nx.DiGraph, node: str) -> bool:
    return graph.out_degree(node) == 0


def leaves(graph: nx.DiGraph) -> list[str]:
    return [n for n in graph.nodes if is_leaf(graph, n)]


def roots(graph: nx.DiGraph) -> list[str]:
    return [n for n in graph.nodes if graph.in_degree(n) == 0]


def tier(graph: nx.DiGraph, node: str) -> int:
    """Height of the node: leaves are tier 0, their parents tier 1, and so on."""
    below = [tier(graph, c) for c in graph.successors(node)]
    return 1 + max(below) if below else 0


def tiers(graph: nx.DiGraph) -> list[list[str]]:
    """Nodes grouped by tier, tier 0 (leaves) first; node order follows the config."""
    by_tier: dict[int, list[str]] = {}
    for node in graph.nodes:
        by_tier.setdefault(tier(graph, node), []).append(node)
    return [by_tier[t] for t in sorted(by_tier)]


def learning_nodes(graph: nx.DiGraph) -> list[str]:
    """The agents of the factory: every root, and every trainable middle node; bottom-up."""
    return [
        n
        for level in tiers(graph)[1:]
        for n in level
        if parent(graph, n) is None or graph.nodes[n]["config"].trainable
    ]
