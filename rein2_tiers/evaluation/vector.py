"""The default backend: all episodes of a job, and all jobs of one env, stepped as one batch.

Episodes run in an ``EpisodeBatch`` (numpy-vectorised classic control, else a loop over
gymnasium envs); the acting network is one batched numpy forward pass per step. Jobs that
share env and network shape (a population: SB3's ``n_envs``, the children of a parent) are
stacked and go through one ``np.matmul`` over their per-agent weights.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

import numpy as np

from rein2_tiers.envs.batched import EpisodeBatch, make_episode_batch
from rein2_tiers.evaluation.base import EvalJob, EvalResult, check_actions, env_key
from rein2_tiers.learners.forward import MLPSpec


class VectorBackend:
    """Batched evaluation; returns equal the serial backend's for the same seeds."""

    def __init__(self) -> None:
        self._batches: dict[tuple[tuple[str, str], int], EpisodeBatch] = {}

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        groups: dict[tuple[object, ...], list[int]] = defaultdict(list)
        for i, job in enumerate(jobs):
            groups[(env_key(job.env), job.spec, len(job.seeds))].append(i)
        results: list[EvalResult | None] = [None] * len(jobs)
        for members in groups.values():
            for i, result in zip(members, self._run_population([jobs[i] for i in members])):
                results[i] = result
        return [r for r in results if r is not None]

    def _batch(self, job: EvalJob, n: int) -> EpisodeBatch:
        key = (env_key(job.env), n)
        if key not in self._batches:
            self._batches[key] = make_episode_batch(job.env.id, job.env.kwargs, n)
        return self._batches[key]

    def _run_population(self, jobs: list[EvalJob]) -> list[EvalResult]:
        spec, episodes = jobs[0].spec, len(jobs[0].seeds)
        batch = self._batch(jobs[0], len(jobs) * episodes)
        seeds = [int(s) for job in jobs for s in job.seeds]
        if len(jobs) == 1:
            returns, steps = _run_single(batch, spec, jobs[0], seeds)
            return [EvalResult(returns, steps)]
        returns, steps = _run_stacked(batch, spec, jobs, seeds, episodes)
        return [
            EvalResult(returns[p], int(steps[p])) for p in range(len(jobs))
        ]

    def close(self) -> None:
        for batch in self._batches.values():
            batch.close()
        self._batches.clear()


def _run_single(batch: EpisodeBatch, spec: MLPSpec, job: EvalJob, seeds: list[int]) -> tuple[np.ndarray, int]:
    params = spec.unpack(job.weights)
    obs = batch.reset(seeds)
    returns = np.zeros(len(seeds))
    steps = 0
    while batch.active.size:
        idx = batch.active
        actions = check_actions(spec.forward(params, obs), job.name)
        obs, rewards, _ = batch.step(actions)
        returns[idx] += rewards
        steps += idx.size
    return returns, steps


def _run_stacked(
    batch: EpisodeBatch, spec: MLPSpec, jobs: list[EvalJob], seeds: list[int], episodes: int
) -> tuple[np.ndarray, np.ndarray]:
    """P agents x N episodes; the forward pass runs over the agents that still have episodes."""
    n_agents = len(jobs)
    stacked = spec.unpack(np.stack([job.weights for job in jobs]))
    obs = batch.reset(seeds)
    obs_dim = obs.shape[1]
    returns = np.zeros(n_agents * episodes)
    steps = np.zeros(n_agents, dtype=np.int64)
    alive = np.arange(n_agents)
    params = stacked
    padded = np.zeros((n_agents, episodes, obs_dim), dtype=np.float32)
    while batch.active.size:
        idx = batch.active
        agent = idx // episodes
        now_alive = np.unique(agent)
        if now_alive.size != alive.size:
            alive = now_alive
            params = [(w[alive], b[alive]) for w, b in stacked]
            padded = np.zeros((alive.size, episodes, obs_dim), dtype=np.float32)
        slot = np.searchsorted(alive, agent)
        padded[slot, idx % episodes] = obs
        actions = spec.forward(params, padded)[slot, idx % episodes]
        check_actions(actions, jobs[int(agent[0])].name)
        obs, rewards, _ = batch.step(actions)
        returns[idx] += rewards
        steps += np.bincount(agent, minlength=n_agents)
    return returns.reshape(n_agents, episodes), steps
