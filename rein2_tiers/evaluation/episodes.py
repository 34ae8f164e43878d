"""The one loop over inner-env episodes: every backend's evaluations run through it.

``run_population`` steps all episodes of P jobs in one episode batch, one forward pass per
step, until every episode has ended; the vector backend gives it a native batch and the batched
engine, the serial backend a one-env gymnasium batch and ``MLPSpec.forward``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rein2_tiers.evaluation import stop
from rein2_tiers.evaluation.base import EvalJob, EvalResult, check_actions
from rein2_tiers.inner.batch import EpisodeBatch
from rein2_tiers.learners.engine import ActingNet, make_net


def run_population(
    batch: EpisodeBatch, jobs: Sequence[EvalJob], net: ActingNet | None = None
) -> list[EvalResult]:
    """P jobs x N episodes in one ``batch`` of P*N (episode ``p*N + i`` is job p's i-th).

    ``net`` (default: the batched engine loaded with the jobs' weights) maps the observations of
    the active episodes to their actions and forgets the episodes that end.
    """
    episodes = len(jobs[0].seeds)
    net = net or make_net(jobs[0].spec, [job.weights for job in jobs], episodes)
    obs = batch.reset([int(s) for job in jobs for s in job.seeds])
    n = len(jobs) * episodes
    returns = np.zeros(n)
    lengths = np.zeros(n, dtype=np.int64)
    t = 0
    while batch.active.size:
        if stop.requested_at is not None:  # a stop signal: honoured within seconds (evaluation.stop)
            stop.check()
        idx = batch.active
        actions = net(obs)
        if actions.dtype.kind == "f":
            _check_finite(actions, idx, jobs, episodes)
        obs, rewards, done = batch.step(actions)
        if idx.size == n:  # every episode still running: ``active`` is 0..n-1, no fancy indexing
            returns += rewards
        else:
            returns[idx] += rewards
        t += 1
        if np.count_nonzero(done):  # not .any(): ~4x cheaper on small arrays, and this runs every step
            lengths[idx[done]] = t
            net.drop(done, batch.active)
    per_job = lengths.reshape(len(jobs), episodes)
    return [
        EvalResult(r, int(n.sum()), n)
        for r, n in zip(returns.reshape(len(jobs), episodes), per_job, strict=True)
    ]


def _check_finite(actions: np.ndarray, idx: np.ndarray, jobs: Sequence[EvalJob], episodes: int) -> None:
    """Name the agent whose actions went NaN or inf (only the error path pays for finding it)."""
    bad = ~np.isfinite(actions.reshape(len(actions), -1)).all(axis=1)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        check_actions(actions[row], jobs[int(idx[row]) // episodes].name)
