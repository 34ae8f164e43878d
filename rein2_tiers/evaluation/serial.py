"""The reference backend: one ``gymnasium.make`` env, one episode at a time, ``MLPSpec.forward``.

It runs the same episode loop as every backend (``run_population``), but one episode per call,
in a one-env gymnasium batch, with the readable forward pass: slow, obviously correct, the
yardstick for the others.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from rein2_tiers.evaluation.base import EvalJob, EvalResult, env_key
from rein2_tiers.evaluation.episodes import run_population
from rein2_tiers.inner.batch import GymEpisodeBatch
from rein2_tiers.learners.engine import ReferenceNet


class SerialBackend:
    """Plain loops, no batching."""

    def __init__(self) -> None:
        self._envs: dict[tuple[str, str], GymEpisodeBatch] = {}

    def _env(self, job: EvalJob) -> GymEpisodeBatch:
        key = env_key(job.env)
        if key not in self._envs:
            self._envs[key] = GymEpisodeBatch(job.env.id, job.env.kwargs, 1)
        return self._envs[key]

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        return [self._run(job) for job in jobs]

    def _run(self, job: EvalJob) -> EvalResult:
        env, net = self._env(job), ReferenceNet(job.spec, job.weights)
        episodes = [run_population(env, [replace(job, seeds=(seed,))], net)[0] for seed in job.seeds]
        returns = np.array([float(e.returns[0]) for e in episodes])
        lengths = np.array([e.steps for e in episodes], dtype=np.int64)
        return EvalResult(returns, int(lengths.sum()), lengths)

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        self._envs.clear()
