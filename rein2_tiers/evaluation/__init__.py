"""Evaluation backends: serial (reference), vector (default), ray (many workers)."""

from __future__ import annotations

from typing import Any

from rein2_tiers import registry
from rein2_tiers.evaluation.base import Backend, EvalJob, EvalResult, screened, screening_env


def make_backend(name: str, **kwargs: Any) -> Backend:
    """Instantiate a registered backend; ``ray`` imports Ray only here, on demand."""
    return registry.resolve("backend", name)(**kwargs)


__all__ = ["Backend", "EvalJob", "EvalResult", "make_backend", "screened", "screening_env"]
