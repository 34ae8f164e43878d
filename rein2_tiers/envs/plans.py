"""Evaluation plans: work that needs backend results, written so many of them share one call.

A plan is a generator that yields the evaluation jobs it needs next, receives their results
(``plan.send(results)``) and finally returns its value. Writing a rollout this way, instead of
calling the backend itself, lets a driver pool the jobs of many plans into ONE
``backend.evaluate`` call: :func:`gather` runs several plans in lockstep (step ``t`` of every
plan in one call), and :func:`run_plan` drives a plan against a backend. Results equal those
of evaluating each job alone: every backend returns per-job results independent of batching.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from typing import Any, TypeVar

from rein2_tiers.evaluation.base import Backend, EvalJob, EvalResult

T = TypeVar("T")
Plan = Generator[list[EvalJob], list[EvalResult], T]
"""Yields job lists, is sent their results, returns its value."""


def run_plan(plan: Plan[T], backend: Backend) -> T:
    """Drive ``plan`` to its end: one ``backend.evaluate`` call per non-empty yield."""
    try:
        jobs = next(plan)
        while True:
            jobs = plan.send(backend.evaluate(jobs) if jobs else [])
    except StopIteration as stop:
        return stop.value


def gather(jobs: Sequence[EvalJob], plans: Sequence[Plan[Any]]) -> Plan[tuple[list[EvalResult], list[Any]]]:
    """``jobs`` and every plan in lockstep: returns (the results of ``jobs``, each plan's value).

    The first yield holds ``jobs`` and each plan's first request; then every round holds the
    next request of each plan still running. A plan that has ended simply drops out.
    """
    values: list[Any] = [None] * len(plans)
    pending: dict[int, list[EvalJob]] = {}
    for i, plan in enumerate(plans):
        try:
            pending[i] = next(plan)
        except StopIteration as stop:
            values[i] = stop.value
    own: list[EvalResult] = []
    first = True
    while first or pending:
        batch = list(jobs) if first else []
        rounds = list(pending.items())
        for _, requested in rounds:
            batch += requested
        results = (yield batch) if batch else []
        pos = 0
        if first:
            own, pos, first = list(results[: len(jobs)]), len(jobs), False
        for i, requested in rounds:
            chunk = list(results[pos : pos + len(requested)])
            pos += len(requested)
            try:
                pending[i] = plans[i].send(chunk)
            except StopIteration as stop:
                values[i] = stop.value
                del pending[i]
    return own, values
