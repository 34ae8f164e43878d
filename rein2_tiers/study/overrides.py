"""Dotted overrides into a config mapping: ``a.b.0.c``, ``nodes.<id>.x``, ``edges.<child>.x``.

An override is applied to the config mapping (the YAML as written, with the defaults filled in)
before validation; ``{seed}`` in a string value becomes the trial's seed. A list is indexed by
position (``hierarchy.nodes.0``) or by id: ``nodes.<id>`` / ``hierarchy.nodes.<id>`` selects the
node with that id and ``edges.<child>`` the edge into that child (a forest: one parent per
child). Missing mapping keys are created, so
``nodes.meta.learner.kwargs.policy_kwargs.net_arch: [256, 256]`` works.
"""

from __future__ import annotations

import copy
import re
from typing import Any

from rein2_tiers.errors import ConfigError


def _select(items: list[Any], key: str, where: str) -> int:
    """Index of ``key`` in a list: a position, a node ``id`` or an edge's ``child``."""
    if re.fullmatch(r"-?\d+", key):
        i = int(key)
        if not -len(items) <= i < len(items):
            raise ConfigError(where, f"index {i} out of range (the list has {len(items)} entries)")
        return i % len(items)
    for field_name in ("id", "child"):
        hits = [i for i, item in enumerate(items) if isinstance(item, dict) and item.get(field_name) == key]
        if len(hits) == 1:
            return hits[0]
    raise ConfigError(where, f"no entry with id (or child) {key!r}")


def apply_override(data: dict[str, Any], dotted: str, value: Any) -> None:
    """Set ``dotted`` (``a.b.0.c``, ``nodes.<id>.x``, ``edges.<child>.x``) in ``data`` in place."""
    parts = dotted.split(".")
    if parts[0] in ("nodes", "edges"):
        parts = ["hierarchy", *parts]
    if not all(parts):
        raise ConfigError(dotted, "empty component in the dotted path")
    node: Any = data
    for i, key in enumerate(parts):
        where = f"{dotted} (at {'.'.join(parts[: i + 1])})"
        last = i == len(parts) - 1
        if isinstance(node, list):
            j = _select(node, key, where)
            if last:
                node[j] = copy.deepcopy(value)
            else:
                node = node[j]
        elif isinstance(node, dict):
            if last:
                node[key] = copy.deepcopy(value)
            else:
                if node.get(key) is None:
                    node[key] = {}
                node = node[key]
        else:
            raise ConfigError(where, f"cannot go into a {type(node).__name__} ({node!r})")


def with_seed(value: Any, seed: int) -> Any:
    """``{seed}`` in a string override becomes the trial's seed (e.g. a per-seed ``init_from`` file)."""
    return value.replace("{seed}", str(seed)) if isinstance(value, str) else value
