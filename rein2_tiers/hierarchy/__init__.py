"""The hierarchy as data: a networkx forest plus pure functions over it."""

from rein2_tiers.hierarchy.build import build_graph
from rein2_tiers.hierarchy.query import children, is_leaf, learning_nodes, leaves, parent, roots, tier, tiers

__all__ = [
    "build_graph",
    "children",
    "is_leaf",
    "learning_nodes",
    "leaves",
    "parent",
    "roots",
    "tier",
    "tiers",
]
