"""The batched forward-pass engine: one agent (``SingleNet``) or a population (``StackedNet``).

``MLPSpec.forward`` is the readable definition of the acting network; this engine runs the
very same arithmetic (one matmul per row, ``forward.matmul_rows``, and the same activation
functions) over float32 buffers kept between calls, as a prebuilt list of in-place numpy
calls per live-episode layout, so its actions equal ``MLPSpec.forward``'s bit for bit.
Finished episodes (and agents) drop out of the batch instead of being computed and ignored.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial
from typing import NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from rein2_tiers.learners.forward import ACTIVATIONS, Activation, MLPSpec, row_operands


class ActingNet(Protocol):
    """Actions for the active episodes of a batch; told when some of them end."""

    def __call__(self, obs: np.ndarray) -> np.ndarray: ...

    def drop(self, done: np.ndarray, active: np.ndarray) -> None: ...


class ReferenceNet:
    """``MLPSpec.forward`` as an :class:`ActingNet`: the readable definition, one call per step."""

    def __init__(self, spec: MLPSpec, weights: np.ndarray) -> None:
        self.spec, self.params = spec, spec.unpack(weights)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.spec.forward(self.params, obs)

    def drop(self, done: np.ndarray, active: np.ndarray) -> None:
        """Nothing to forget: every call gets exactly the active episodes."""


def make_net(spec: MLPSpec, weights: Sequence[np.ndarray], episodes: int) -> SingleNet | StackedNet:
    """The acting network(s) of agents sharing ``spec``, each run on ``episodes`` episodes."""
    return SingleNet(spec, weights, episodes) if len(weights) == 1 else StackedNet(spec, weights, episodes)


Call = Callable[[], object]


class _Plan(NamedTuple):
    """The forward pass over fixed buffer views, as a flat list of numpy calls."""

    x: np.ndarray  # input rows to fill, (rows, d)
    calls: list[Call]
    q: np.ndarray  # last-layer outputs of the read-out rows, (rows, n_out)
    actions: np.ndarray | None  # argmax output, or None for Box heads


def _activation_calls(h: np.ndarray, activation: Activation) -> list[Call]:
    """The in-place activation of one hidden layer (the same function ``MLPSpec.forward`` applies)."""
    return [] if activation == "identity" else [partial(ACTIVATIONS[activation], h)]


class _Net:
    """Float32 activation buffers and the plans that run ``MLPSpec.forward`` on them.

    A plan is built once per live-episode layout and kept; a step then costs its numpy calls
    only. The arithmetic (a matmul per row, then bias and activation) is exactly
    ``MLPSpec.forward``'s, so results equal the serial backend's.
    """

    def __init__(self, spec: MLPSpec, weights: Sequence[np.ndarray], rows: int) -> None:
        self.spec = spec
        self.params = spec.unpack_stack(weights)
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
            x_rows, w_rows = row_operands(x, w)  # built once per plan, not per step
            calls += [partial(np.matmul, x_rows, w_rows, out=h[..., None, :]), partial(np.add, h, b, out=h)]
            if n < len(weights) - 1:
                calls += _activation_calls(h, self.spec.activation)
        q = self.buffers[-1][:live]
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

    def __init__(self, spec: MLPSpec, weights: Sequence[np.ndarray], episodes: int) -> None:
        super().__init__(spec, weights[:1], episodes)
        self._weights = [(w[0], b[0]) for w, b in self.params]

    def load(self, weights: Sequence[np.ndarray]) -> None:
        """Refill the weights in place (the plans keep pointing at them)."""
        self.spec.unpack_stack(weights[:1], out=self.params)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        live = len(obs)
        plan = self._plans.get((live,))
        if plan is None:
            plan = self._plans[(live,)] = self._plan((live,), live, self._weights)
        plan.x[:live] = obs
        return self._run(plan)

    def drop(self, done: np.ndarray, active: np.ndarray) -> None:
        """Nothing to do: the next call simply has fewer rows."""


class StackedNet(_Net):
    """The acting networks of P agents, run on the live episodes of a P x N batch.

    Live episodes sit in a (k, M) layout: k agents that still have episodes, M rows each
    (the most live episodes any of them has). ``pos`` maps the batch's active
    episodes to rows. When an agent finishes, a live agent's weights move into its slot, so
    each death copies one agent's weights instead of re-slicing all of them.
    """

    # Set by ``_layout`` (first called from ``__init__`` via ``_start``).
    k: int
    rows: int
    pos: npt.NDArray[np.int64]
    _current: _Plan

    def __init__(self, spec: MLPSpec, weights: Sequence[np.ndarray], episodes: int) -> None:
        self.n_agents, self.episodes = len(weights), episodes
        super().__init__(spec, weights, self.n_agents * self.episodes)
        self._start()

    def load(self, weights: Sequence[np.ndarray]) -> None:
        """Refill the weights in place (the plans keep pointing at them)."""
        self.spec.unpack_stack(weights, out=self.params)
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
        if np.count_nonzero(counts) * int(counts.max()) < self.k * self.rows:
            self._layout(active, counts)

    def _layout(self, active: np.ndarray, counts: np.ndarray) -> None:
        k = int(np.count_nonzero(counts))
        if k < self.k:
            self._compact(counts > 0, k)
        self.k, self.rows = k, int(counts.max())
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
