"""The default backend: all episodes of a job, and all jobs of one env, stepped as one batch.

Episodes run in an ``EpisodeBatch`` (numpy-vectorised classic control, else a loop over
gymnasium envs). Jobs that share env, network shape and episode count (a population: SB3's
``n_envs``, the children of a parent) are stacked: one ``np.matmul`` call per layer over their
per-agent weights (a product per row, ``forward.matmul_rows``) covers every running episode of
every agent. Nothing is allocated per
step beyond what the env does: weights and activations live in float32 buffers kept between
calls, each step runs a prebuilt list of in-place numpy calls, and a finished episode (or
agent) drops out of the batch instead of being computed and ignored.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

from rein2_tiers.evaluation.base import EvalJob, EvalResult, env_key
from rein2_tiers.evaluation.episodes import run_population
from rein2_tiers.inner.batch import EpisodeBatch, make_episode_batch
from rein2_tiers.learners.engine import SingleNet, StackedNet, make_net
from rein2_tiers.learners.forward import MLPSpec

MAX_CACHED_NETS = 8
"""Networks (weights + activation buffers) kept between calls, one per (spec, P, N) seen."""


class VectorBackend:
    """Batched evaluation; returns equal the serial backend's for the same seeds."""

    def __init__(self) -> None:
        self._batches: dict[tuple[tuple[str, str], int], EpisodeBatch] = {}
        self._nets: dict[tuple[MLPSpec, int, int], SingleNet | StackedNet] = {}

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        groups: dict[tuple[object, ...], list[int]] = defaultdict(list)
        for i, job in enumerate(jobs):
            groups[(env_key(job.env), job.spec, len(job.seeds))].append(i)
        results: list[EvalResult | None] = [None] * len(jobs)
        for members in groups.values():
            population = [jobs[i] for i in members]
            batch = self._batch(population[0], len(members) * len(population[0].seeds))
            for i, result in zip(
                members, run_population(batch, population, self._net(population)), strict=True
            ):
                results[i] = result
        return [r for r in results if r is not None]

    def _batch(self, job: EvalJob, n: int) -> EpisodeBatch:
        key = (env_key(job.env), n)
        if key not in self._batches:
            self._batches[key] = make_episode_batch(job.env.id, job.env.kwargs, n)
        return self._batches[key]

    def _net(self, jobs: list[EvalJob]) -> SingleNet | StackedNet:
        """The cached network for this population shape, loaded with the jobs' weights."""
        key = (jobs[0].spec, len(jobs), len(jobs[0].seeds))
        net = self._nets.pop(key, None)
        if net is not None:
            net.load([job.weights for job in jobs])
        else:
            net = _make_net(jobs)
        if len(self._nets) >= MAX_CACHED_NETS:
            self._nets.pop(next(iter(self._nets)))
        self._nets[key] = net  # most recently used last
        return net

    def close(self) -> None:
        for batch in self._batches.values():
            batch.close()
        self._batches.clear()
        self._nets.clear()


def _make_net(jobs: Sequence[EvalJob]) -> SingleNet | StackedNet:
    """The acting network(s) of jobs sharing spec and episode count, loaded with their weights."""
    return make_net(jobs[0].spec, [job.weights for job in jobs], len(jobs[0].seeds))
