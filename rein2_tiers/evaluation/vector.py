"""The default backend: all episodes of a job, and all jobs of one env, stepped as one batch.

Episodes run in an ``EpisodeBatch`` (numpy-vectorised classic control, else a loop over
gymnasium envs). Jobs that share env, network shape and episode count (a population: SB3's
``n_envs``, the children of a parent) are stacked: one ``np.matmul`` per layer over their
per-agent weights covers every running episode of every agent. Nothing is allocated per
step beyond what the env does: weights and activations live in float32 buffers kept between
calls, each step runs a prebuilt list of in-place numpy calls, and a finished episode (or
agent) drops out of the batch instead of being computed and ignored.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Sequence
from functools import partial
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from rein2_tiers.envs.batched import EpisodeBatch, make_episode_batch
from rein2_tiers.evaluation.base import EvalJob, EvalResult, check_actions, env_key
from rein2_tiers.learners.forward import Activation, MLPSpec, activate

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
            net.load(jobs)
        else:
            net = make_net(jobs)
        if len(self._nets) >= MAX_CACHED_NETS:
            self._nets.pop(next(iter(self._nets)))
        self._nets[key] = net  # most recently used last
        return net

    def close(self) -> None:
        for batch in self._batches.values():
            batch.close()
        self._batches.clear()
        self._nets.clear()


def make_net(jobs: Sequence[EvalJob]) -> SingleNet | StackedNet:
    """The acting network(s) of jobs sharing spec and episode count, loaded with their weights."""
    return SingleNet(jobs) if len(jobs) == 1 else StackedNet(jobs)


def run_population(
    batch: EpisodeBatch, jobs: Sequence[EvalJob], net: SingleNet | StackedNet | None = None
) -> list[EvalResult]:
    """P jobs x N episodes in one ``batch`` of P*N (episode ``p*N + i`` is job p's i-th)."""
    episodes = len(jobs[0].seeds)
    net = net or make_net(jobs)
    obs = batch.reset([int(s) for job in jobs for s in job.seeds])
    returns = np.zeros(len(jobs) * episodes)
    lengths = np.zeros(len(jobs) * episodes, dtype=np.int64)
    t = 0
    while batch.active.size:
        idx = batch.active
        actions = net(obs)
        if actions.dtype.kind == "f":
            _check_finite(actions, idx, jobs, episodes)
        obs, rewards, done = batch.step(actions)
        returns[idx] += rewards
        t += 1
        if done.any():
            lengths[idx[done]] = t
            net.drop(done, batch.active)
    steps = lengths.reshape(len(jobs), episodes).sum(axis=1)
    return [EvalResult(r, int(s)) for r, s in zip(returns.reshape(len(jobs), episodes), steps, strict=True)]


def _check_finite(actions: np.ndarray, idx: np.ndarray, jobs: Sequence[EvalJob], episodes: int) -> None:
    """Name the agent whose actions went NaN or inf (only the error path pays for finding it)."""
    bad = ~np.isfinite(actions.reshape(len(actions), -1)).all(axis=1)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        check_actions(actions[row], jobs[int(idx[row]) // episodes].name)


Call = Callable[[], object]


class _Plan(NamedTuple):
    """The forward pass over fixed buffer views, as a flat list of numpy calls."""

    x: np.ndarray  # input rows to fill, (rows, d)
    calls: list[Call]
    q: np.ndarray  # last-layer outputs of the read-out rows, (rows, n_out)
    actions: np.ndarray | None  # argmax output, or None for Box heads


def _activation_calls(h: np.ndarray, activation: Activation) -> list[Call]:
    """The in-place activation of one hidden layer."""
    if activation == "relu":
        return [partial(np.maximum, h, 0.0, out=h)]
    if activation == "tanh":
        return [partial(np.tanh, h, out=h)]
    if activation == "identity":
        return []
    return [lambda: np.copyto(h, activate(h, activation))]


class _Net:
    """Float32 activation buffers and the plans that run ``MLPSpec.forward`` on them.

    A plan is built once per live-episode layout and kept; a step then costs its numpy calls
    only. The arithmetic (padded matrices, matmul shapes per row) is exactly
    ``MLPSpec.forward``'s, so results equal the serial backend's.
    """

    def __init__(self, jobs: Sequence[EvalJob], rows: int) -> None:
        self.spec = spec = jobs[0].spec
        self.params = spec.unpack_stack([job.weights for job in jobs])
        widths = [spec.layers[0][0], *(b.shape[-1] for _, b in self.params)]
        self.buffers = [np.zeros((rows, width), dtype=np.float32) for width in widths]
        self.argmax = np.zeros(rows, dtype=np.int64) if spec.head == "argmax" else None
        self._plans: dict[tuple[int, ...], _Plan] = {}

    def _plan(self, shape: tuple[int, ...], live: int, weights: list[tuple[np.ndarray, np.ndarray]]) -> _Plan:
        """Buffer views of ``shape`` ((rows,) or (agents, rows)); the first ``live`` rows are read out."""
        size = int(np.prod(shape))
        views = [buf[:size].reshape(*shape, -1) for buf in self.buffers]
        calls: list[Call] = []
        for n, ((w, b), x, h) in enumerate(zip(weights, views, views[1:], strict=False)):
            calls += [partial(np.matmul, x, w, out=h), partial(np.add, h, b, out=h)]
            if n < len(weights) - 1:
                calls += _activation_calls(h, self.spec.activation)
        q = self.buffers[-1][:live, : self.spec.n_out]
        actions = None
        if self.argmax is not None:
            actions = self.argmax[:live]
            calls.append(partial(q.argmax, axis=-1, out=actions))
        return _Plan(self.buffers[0][:size], calls, q, actions)

    def _run(self, plan: _Plan) -> np.ndarray:
        for call in plan.calls:
            call()
        return self.spec.to_actions(plan.q) if plan.actions is None else plan.actions


class SingleNet(_Net):
    """One agent: the live episodes are the first rows, in the batch's ``active`` order."""

    def __init__(self, jobs: Sequence[EvalJob]) -> None:
        super().__init__(jobs, max(len(jobs[0].seeds), 2))
        self._weights = [(w[0], b[0]) for w, b in self.params]

    def load(self, jobs: Sequence[EvalJob]) -> None:
        """Refill the weights in place (the plans keep pointing at them)."""
        self.spec.unpack_stack([jobs[0].weights], out=self.params)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        live = len(obs)
        plan = self._plans.get((live,))
        if plan is None:
            plan = self._plans[(live,)] = self._plan((max(live, 2),), live, self._weights)  # 2: see MIN_WIDTH
        plan.x[:live] = obs
        return self._run(plan)

    def drop(self, done: np.ndarray, active: np.ndarray) -> None:
        """Nothing to do: the next call simply has fewer rows."""


class StackedNet(_Net):
    """The acting networks of P agents, run on the live episodes of a P x N batch.

    Live episodes sit in a (k, M) layout: k agents that still have episodes, M rows each
    (the most live episodes any of them has, at least 2). ``pos`` maps the batch's active
    episodes to rows. When an agent finishes, a live agent's weights move into its slot, so
    each death copies one agent's weights instead of re-slicing all of them.
    """

    # Set by ``_layout`` (first called from ``__init__`` via ``_start``).
    k: int
    rows: int
    pos: npt.NDArray[np.int64]
    _current: _Plan

    def __init__(self, jobs: Sequence[EvalJob]) -> None:
        self.n_agents, self.episodes = len(jobs), len(jobs[0].seeds)
        super().__init__(jobs, self.n_agents * max(self.episodes, 2))
        self._start()

    def load(self, jobs: Sequence[EvalJob]) -> None:
        """Refill the weights in place (the plans keep pointing at them)."""
        self.spec.unpack_stack([job.weights for job in jobs], out=self.params)
        self._start()

    def _start(self) -> None:
        """Every agent in its own slot, every episode live."""
        self._agent_in_slot = np.arange(self.n_agents)
        self._slot_of_agent = np.arange(self.n_agents)
        self.k = self.n_agents
        self._layout(np.arange(self.n_agents * self.episodes), np.full(self.n_agents, self.episodes))

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Actions of the active episodes (in the batch's ``active`` order)."""
        self._current.x[self.pos] = obs
        return self._run(self._current)[self.pos]

    def drop(self, done: np.ndarray, active: np.ndarray) -> None:
        """Forget the episodes that just ended; re-lay out once fewer rows suffice."""
        self.pos = self.pos[~done]
        if not active.size:
            return
        counts = np.bincount(active // self.episodes, minlength=self.n_agents)
        if np.count_nonzero(counts) * max(int(counts.max()), 2) < self.k * self.rows:
            self._layout(active, counts)

    def _layout(self, active: np.ndarray, counts: np.ndarray) -> None:
        k = int(np.count_nonzero(counts))
        if k < self.k:
            self._compact(counts > 0, k)
        self.k, self.rows = k, max(int(counts.max()), 2)
        agent = active // self.episodes
        rank = np.arange(active.size) - (np.cumsum(counts) - counts)[agent]
        self.pos = self._slot_of_agent[agent] * self.rows + rank
        plan = self._plans.get((k, self.rows))
        if plan is None:
            weights = [(w[:k], b[:k, None, :]) for w, b in self.params]
            plan = self._plans[(k, self.rows)] = self._plan((k, self.rows), k * self.rows, weights)
        self._current = plan

    def _compact(self, alive: np.ndarray, k: int) -> None:
        """Move live agents from slots >= k into the slots < k of finished ones."""
        in_use = self._agent_in_slot[: self.k]
        holes = np.flatnonzero(~alive[in_use[:k]])
        movers = k + np.flatnonzero(alive[in_use[k:]])
        for hole, mover in zip(holes, movers, strict=False):
            for w, b in self.params:
                w[hole], b[hole] = w[mover], b[mover]
            in_use[hole] = in_use[mover]
        self._slot_of_agent[in_use[:k]] = np.arange(k)
