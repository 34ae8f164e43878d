"""Trials as Ray tasks: on a local Ray (``--ray``) or an existing cluster (``--address auto|HOST:PORT``).

A worker node that dies mid-trial (killed, preempted, out of memory) loses only that trial's work
since its last checkpoint: the driver sees the task fail with a system error (not the trial's own
exception), re-queues it, and the next worker resumes the run directory from its checkpoint, which
is bit-identical to an uninterrupted run. Every node must see the same study folder (a shared
file system) and run the same rein2_tiers; see docs/guide/studies.md.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

from rein2_tiers.errors import ConfigError

MAX_REQUEUES = 3
"""How often one trial is re-queued after losing its worker before it counts as failed."""

Job = dict[str, Any]
Done = Callable[[Job, Callable[[], dict[str, Any]]], None]


def _lost_worker(err: BaseException) -> bool:
    """Whether a task failed because its worker or node went away (not because the trial raised)."""
    import ray.exceptions as rex

    if isinstance(err, rex.RayTaskError):  # the trial's own exception, raised in the worker
        return False
    lost = (rex.WorkerCrashedError, rex.NodeDiedError, rex.ObjectLostError, rex.LocalRayletDiedError)
    return isinstance(err, lost)


def run_on_ray(
    task: Callable[[Job], dict[str, Any]],
    jobs: list[Job],
    workers: int,
    address: str | None,
    done: Done,
    log: Callable[[str], None],
) -> None:
    """Run ``task(job)`` per job as Ray tasks (1 CPU each), re-queueing those whose worker was lost."""
    try:
        import ray
    except ImportError:
        raise ConfigError("--ray", "Ray is not installed: pip install 'rein2_tiers[ray]'") from None
    if address:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(task)
        pending = {remote.remote(job): job for job in jobs}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                job = pending.pop(ref)
                try:
                    value = ray.get(ref)
                except Exception as err:
                    if _lost_worker(err) and job.get("requeued", 0) < MAX_REQUEUES:
                        job["requeued"] = job.get("requeued", 0) + 1
                        log(f"  requeued {job['id']}: its worker was lost ({type(err).__name__})")
                        pending[remote.remote(job)] = job
                        continue
                    done(job, partial(_raise, err))
                    continue
                done(job, partial(_value, value))
    finally:
        ray.shutdown()


def _raise(err: BaseException) -> dict[str, Any]:
    raise err


def _value(value: dict[str, Any]) -> dict[str, Any]:
    return value
