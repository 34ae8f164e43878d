"""A stop request (SIGINT / SIGTERM) that every evaluation loop honours within seconds.

The trainer notes a stop signal and stops at its next safe point (a rollout start: a checkpoint
there). An evaluation that runs long (huge episode counts, episodes that barely end) or an SB3
update that does (many epochs of many minibatches) would delay that point indefinitely, so the one
episode loop (``episodes.run_population``), the Ray backend's wait and every optimizer step of a
run (:func:`check_update`, a torch step pre-hook) call :func:`check`: once a request is
:data:`GRACE` seconds old, or at once in ``immediate`` mode (before the first checkpoint, during
export: no safe point to wait for), it raises :class:`~rein2_tiers.errors.EvaluationStopped`, which
the trainer reports in one line.
"""

from __future__ import annotations

import time

from rein2_tiers.errors import EvaluationStopped

GRACE = 3.0
"""Seconds an evaluation may keep running after a stop request while a safe point is awaited."""

requested_at: float | None = None
"""``time.monotonic()`` of the pending request, or None (read in the hot loop: a plain global)."""
_signum = 0
_phase: str | None = None


def request(signum: int) -> None:
    """Note a stop request (from a signal handler)."""
    global requested_at, _signum
    if requested_at is None:
        requested_at, _signum = time.monotonic(), signum


def immediate(phase: str | None) -> None:
    """``phase`` (e.g. ``"export"``): a request stops evaluations at once; None: after :data:`GRACE`."""
    global _phase
    _phase = phase


def clear() -> None:
    global requested_at, _signum, _phase
    requested_at, _signum, _phase = None, 0, None


def check(phase: str | None = None) -> None:
    """Raise EvaluationStopped if a pending request may not wait any longer (``phase``: where it comes,
    e.g. ``"update"`` from an optimizer step; the export's phase wins)."""
    if requested_at is not None and (_phase is not None or time.monotonic() - requested_at >= GRACE):
        raise EvaluationStopped(_signum, _phase or phase)


def check_update(optimizer: object, args: object, kwargs: object) -> None:
    """A torch optimizer step pre-hook: an SB3 update (``n_epochs`` x minibatches of steps) that would
    hold a stop request past :data:`GRACE` is cut between two steps (the last checkpoint is intact)."""
    check("update")
