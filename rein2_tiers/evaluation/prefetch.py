"""Evaluate an agent's known next re-check together with its screening episodes: one batch, not two.

A generated agent is screened on N episodes inside its parent's outer-env step; when its score
matches the best one so far, the best-agent tracker re-scores the same weights on R fresh
episodes right after. While no agent has beaten the env's lowest possible score (MountainCar:
every agent at -200), that re-check is certain and its seeds are known in advance, so
:class:`PrefetchBackend` runs the N + R episodes as one batch (one forward pass per step over
both) and answers the re-check from memory.

It is pure memoisation: an episode's return depends only on (env, acting network, weights,
seed), and every backend's per-row forward pass is independent of the batch it is in
(``forward.matmul_rows``), so each result equals the one the two separate calls would give. A
prefetched result is served only to a job with equal env, spec, weights and seeds; any other
job (or one whose prediction failed) is evaluated as usual.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from rein2_tiers.evaluation.base import Backend, EvalJob, EvalResult, env_key


class PrefetchBackend:
    """Wraps a backend; ``expect(name, seeds)`` attaches re-check seeds to the next jobs named ``name``."""

    def __init__(self, backend: Backend) -> None:
        self.backend = backend
        self._expected: dict[str, list[tuple[int, ...]]] = {}
        self._done: list[tuple[EvalJob, EvalResult]] = []
        self.hits = 0

    def expect(self, name: str, seeds: Sequence[tuple[int, ...]]) -> None:
        """The next evaluate call's jobs named ``name`` (in order) will be re-checked on ``seeds[i]``."""
        self._expected[name] = [tuple(s) for s in seeds]

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        results: list[EvalResult | None] = [self._recall(job) for job in jobs]
        todo = [i for i, r in enumerate(results) if r is None]
        if not todo:
            return [r for r in results if r is not None]
        expected, self._expected = self._expected, {}
        extras = [expected.get(jobs[i].name, []) for i in todo]
        extra = [queue.pop(0) if queue else () for queue in extras]
        run = [
            replace(jobs[i], seeds=jobs[i].seeds + e) if e else jobs[i]
            for i, e in zip(todo, extra, strict=True)
        ]
        if any(extra):
            self._done = []  # a new prefetch replaces the unused ones
        for i, e, job, result in zip(todo, extra, run, self.backend.evaluate(run), strict=True):
            results[i] = self._split(jobs[i], job, result) if e else result
        return [r for r in results if r is not None]

    def _split(self, asked: EvalJob, ran: EvalJob, result: EvalResult) -> EvalResult:
        """The asked job's part of a merged result; remember the re-check part."""
        n = len(asked.seeds)
        if result.lengths is None:  # this backend cannot split steps: run the asked job alone
            return self.backend.evaluate([asked])[0]
        later = replace(ran, seeds=ran.seeds[n:], weights=np.array(ran.weights, copy=True))
        self._done.append((later, _part(result, n, None)))
        return _part(result, 0, n)

    def _recall(self, job: EvalJob) -> EvalResult | None:
        for k, (done, result) in enumerate(self._done):
            if (
                done.seeds == tuple(job.seeds)
                and done.name == job.name
                and done.spec == job.spec
                and env_key(done.env) == env_key(job.env)
                and _same_bits(done.weights, job.weights)
            ):
                del self._done[k]
                self.hits += 1
                return result
        return None

    def close(self) -> None:
        self._done, self._expected = [], {}
        self.backend.close()


def _part(result: EvalResult, start: int, stop: int | None) -> EvalResult:
    assert result.lengths is not None
    lengths = result.lengths[start:stop]
    return EvalResult(result.returns[start:stop], int(lengths.sum()), lengths)


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal bit for bit (``array_equal`` would take -0.0 for 0.0)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
