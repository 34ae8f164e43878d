"""The bounds of the configuration: node names and the largest sizes a run may ask for.

Every number a config holds has a ceiling, so a hostile or mistyped value is refused when the
config is read, never an allocation or a wait (:mod:`rein2_tiers.config.schema` uses them).
"""

from __future__ import annotations

import re
from typing import Annotated

from pydantic import AfterValidator

TORCH_THREADS = 1
"""Default ``train.torch_threads``: the nets are tiny; a second thread gains nothing on an idle
machine and contends on a busy one (docs/record/performance.md)."""


MAX_ID_LENGTH = 64
_NODE_ID = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]*")


def check_node_id(value: str) -> str:
    """A node id is a name, never a path: it becomes file names (``prepared/<id>.zip``) and CSV columns."""
    if (
        not isinstance(value, str)
        or not _NODE_ID.fullmatch(value)
        or ".." in value
        or len(value) > MAX_ID_LENGTH
    ):
        raise ValueError(
            f"{value!r} is not a node name: letters, digits, '_', '-' and '.' only, not starting with "
            f"'.', no '..', at most {MAX_ID_LENGTH} characters"
        )
    return value


NodeId = Annotated[str, AfterValidator(check_node_id)]
"""A node id, checked by :func:`check_node_id`."""

MAX_EPISODE_STEPS = 1_000_000
"""Largest ``env.kwargs.max_episode_steps``: an episode must end, and a stop signal must not wait."""
MAX_EPISODES = 100_000
"""Largest episode count of one evaluation (the vector backend runs them all at once)."""
MAX_LAYER = 16_384
"""Largest hidden layer."""
MAX_HIDDEN_WEIGHTS = 20_000_000
"""Largest sum of hidden-to-hidden weights of one network (80 MB of float32 per copy)."""
MAX_N_ENVS = 1024
"""Largest ``train.n_envs``."""
MAX_ACTION = 1e6
"""Largest ``outer.action_scale`` / ``outer.action_bound`` (weights stay far inside float32)."""
MAX_STEPS = 1_000_000_000
"""Largest meta-step count (``train.meta_steps``, ``block_steps``, ``checkpoint_every``): years of a run."""
