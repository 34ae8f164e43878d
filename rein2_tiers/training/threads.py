"""The torch thread count of a run: a run setting (``train.torch_threads``), not the environment's.

torch splits a matrix product's sums over its threads, so the same seed on one thread and on two
gives different floats, and from there a different run (other agents, another inner-step count).
The count therefore comes from the config, and every entry point that runs SB3 (``train()``,
``evaluate_prepared()``, a study's trials, which call ``train()``) applies it for its own duration;
``OMP_NUM_THREADS`` does not decide it.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch


@contextmanager
def torch_threads(count: int) -> Iterator[None]:
    """Run torch on ``count`` threads inside the block; the caller's own setting is back after it."""
    before = torch.get_num_threads()
    torch.set_num_threads(count)
    try:
        yield
    finally:
        torch.set_num_threads(before)
