"""The Ray backend: evaluation jobs spread over long-lived Ray actors, locally or on a cluster.

This is the only module of the package that imports ``ray``, and it does so lazily, so the
package (and this module) import without it. Each actor runs the in-process backend on its
share of the jobs (vector if that module imports in the worker, else serial), so the
episode loop exists once and returns equal the serial backend's. Actors keep their envs
between calls. A worker that dies mid-evaluation is replaced and its chunk re-run on the
fresh one, so a call's results never depend on which workers survived.
"""

from __future__ import annotations

import itertools
import logging
import os
import shutil
import tempfile
from collections.abc import Sequence
from types import ModuleType
from typing import Any

from rein2_tiers.errors import ConfigError, EvaluationError, Rein2Error
from rein2_tiers.evaluation import stop
from rein2_tiers.evaluation.base import Backend, EvalJob, EvalResult

INSTALL_HINT = "the ray backend needs Ray: pip install 'rein2_tiers[ray]'"
START_TIMEOUT_S = 300.0

_log = logging.getLogger(__name__)


def import_ray() -> ModuleType:
    """Import Ray on demand, with an install hint instead of a bare ModuleNotFoundError."""
    try:
        import ray
    except ImportError as err:
        raise ImportError(INSTALL_HINT) from err
    return ray


def local_backend() -> tuple[Backend, str]:
    """The backend an actor runs, and why: vector if its module imports here, else serial."""
    try:
        from rein2_tiers.evaluation.vector import VectorBackend
    except Exception as err:  # any failure to import means "not available in this worker"
        from rein2_tiers.evaluation.serial import SerialBackend

        return SerialBackend(), f"serial (vector unavailable: {err})"
    return VectorBackend(), "vector"


class EvalWorker:
    """The body of one Ray actor: a local backend whose envs live as long as the actor."""

    def __init__(self) -> None:
        self.backend, self.kind = local_backend()

    def describe(self) -> str:
        """Which local backend this worker runs (also serves as the "actor is up" probe)."""
        return self.kind

    def pid(self) -> int:
        return os.getpid()

    def evaluate(self, jobs: list[EvalJob]) -> list[EvalResult]:
        return self.backend.evaluate(jobs)


def balanced_chunks(n: int, k: int) -> list[range]:
    """Split ``range(n)`` into at most ``k`` contiguous non-empty ranges, sizes differing by <= 1.

    Contiguous ranges keep the result order trivial and keep jobs of one population together.
    """
    k = min(k, n)
    if k <= 0:
        return []
    size, extra = divmod(n, k)
    bounds = [i * size + min(i, extra) for i in range(k + 1)]
    return [range(a, b) for a, b in itertools.pairwise(bounds)]


class RayBackend:
    """Evaluation over ``num_workers`` Ray actors; returns equal the serial backend's.

    ``address``: join that cluster; otherwise reuse an initialised Ray, or start a quiet
    local one with ``num_workers`` CPUs. ``close()`` kills this backend's actors and shuts
    down Ray only if this backend started (or connected) it. ``max_retries``: how many times
    one chunk may lose its worker in one call before ``EvaluationError``.
    """

    def __init__(self, address: str | None = None, num_workers: int = 2, *, max_retries: int = 3) -> None:
        if num_workers < 1:
            raise ConfigError("evaluation.num_workers", f"must be at least 1, got {num_workers}")
        try:
            self._ray = import_ray()
        except ImportError as err:
            raise ConfigError("evaluation.backend", str(err)) from err
        self.num_workers = num_workers
        self.max_retries = max_retries
        self.replaced = 0
        self._temp_dir: str | None = None
        self._owns_ray = self._connect(address)
        # Default actor resources (1 CPU to place, 0 while alive) so that a second backend
        # on the same Ray never waits for CPUs; SPREAD puts actors on different nodes.
        self._actor_cls = self._ray.remote(scheduling_strategy="SPREAD")(EvalWorker)
        self._actors: list[Any] = [self._actor_cls.remote() for _ in range(num_workers)]
        self.worker_backend = self._wait_started()

    @property
    def actors(self) -> tuple[Any, ...]:
        """The current actor handles (for inspection and fault-injection tests)."""
        return tuple(self._actors)

    def _connect(self, address: str | None) -> bool:
        """Join ``address``, reuse a running Ray, or start a local one; True if we started it."""
        ray = self._ray
        if ray.is_initialized():
            return False
        quiet: dict[str, Any] = {"logging_level": logging.ERROR, "log_to_driver": False}
        if address is None:
            # Ray's session folder goes in a folder of ours, removed by close(): no /tmp/ray litter.
            self._temp_dir = tempfile.mkdtemp(prefix="r2-")  # short: socket paths < 108 chars
            ray.init(num_cpus=self.num_workers, include_dashboard=False, _temp_dir=self._temp_dir, **quiet)
            return True
        try:
            ray.init(address=address, **quiet)
        except (ConnectionError, RuntimeError, ValueError) as err:
            raise ConfigError("evaluation.address", f"cannot connect to Ray at {address!r}: {err}") from err
        return True

    def _wait_started(self) -> str:
        """Block until every actor is up, so a broken worker setup fails here, not mid-run."""
        ray = self._ray
        try:
            kinds = ray.get([a.describe.remote() for a in self._actors], timeout=START_TIMEOUT_S)
        except (ray.exceptions.RayActorError, ray.exceptions.GetTimeoutError) as err:
            self.close()
            raise EvaluationError(f"ray workers failed to start: {err}") from err
        return str(kinds[0])

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        """One remote call per actor, on a balanced contiguous chunk; results in job order."""
        if not self._actors:
            raise EvaluationError("the ray backend is closed")
        chunks = balanced_chunks(len(jobs), len(self._actors))
        refs = [self._ray.put([jobs[i] for i in chunk]) for chunk in chunks]
        return [result for part in self._run_chunks(refs) for result in part]

    def _run_chunks(self, refs: list[Any]) -> list[list[EvalResult]]:
        """Chunk ``i`` runs on actor ``i``; a chunk whose actor dies is re-run on its replacement."""
        ray = self._ray
        out: list[list[EvalResult]] = [[] for _ in refs]
        failures = [0] * len(refs)
        pending = {self._actors[i].evaluate.remote(ref): i for i, ref in enumerate(refs)}
        while pending:
            stop.check()
            done, _ = ray.wait(list(pending), num_returns=1, timeout=0.5)
            if not done:
                continue
            (ready,) = done
            i = pending.pop(ready)
            try:
                out[i] = ray.get(ready)
            except ray.exceptions.RayActorError as err:
                failures[i] += 1
                self._replace(i, err)
                if failures[i] > self.max_retries:
                    raise EvaluationError(
                        f"ray worker {i} died {failures[i]} times on the same jobs; giving up: {err}"
                    ) from err
                pending[self._actors[i].evaluate.remote(refs[i])] = i
            except ray.exceptions.RayTaskError as err:
                # A job's own error (e.g. NaN actions): surface it as raised, one line for the CLI.
                if isinstance(err.cause, Rein2Error):
                    raise err.cause from err
                raise
        return out

    def _replace(self, i: int, err: Exception) -> None:
        _log.warning("ray worker %d died (%s); replacing it and retrying its jobs", i, type(err).__name__)
        self._ray.kill(self._actors[i])
        self._actors[i] = self._actor_cls.remote()
        self.replaced += 1

    def close(self) -> None:
        """Kill this backend's actors; shut Ray down only if this backend started it."""
        if self._ray.is_initialized():
            for actor in self._actors:
                self._ray.kill(actor)
        self._actors = []
        if self._owns_ray and self._ray.is_initialized():
            self._ray.shutdown()
        self._owns_ray = False
        if self._temp_dir is not None:
            shutil.rmtree(self._temp_dir, ignore_errors=True)
            self._temp_dir = None
