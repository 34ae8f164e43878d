"""A search's points as Ray tasks (1 CPU each) on a local Ray or a cluster, for ``rein2 study tune``.

As for a study (``cluster.py``): a point whose worker or node was lost is submitted again (at most
``MAX_REQUEUES`` times) and its seeds resume from their checkpoints; the journal file and the
search folder must be on a file system every node shares.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

from rein2_tiers.errors import ConfigError
from rein2_tiers.study.cluster import MAX_REQUEUES, _lost_worker, _raise, _value

Job = dict[str, Any]


class RayPool:
    """submit / next / close over Ray tasks, re-queueing a point whose worker went away."""

    def __init__(self, task: Callable[[Job], dict[str, Any]], workers: int, address: str | None) -> None:
        try:
            import ray
        except ImportError:
            raise ConfigError("--ray", "Ray is not installed: pip install 'rein2_tiers[ray]'") from None
        self.ray = ray
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=max(1, workers), include_dashboard=False, log_to_driver=False)
        self.remote = ray.remote(num_cpus=1, max_retries=0)(task)
        self.pending: dict[Any, Job] = {}

    def submit(self, job: Job) -> None:
        self.pending[self.remote.remote(job)] = job

    def next(self) -> tuple[Job, Callable[[], dict[str, Any]]]:
        while True:
            ready, _ = self.ray.wait(list(self.pending), num_returns=1)
            job = self.pending.pop(ready[0])
            try:
                return job, partial(_value, self.ray.get(ready[0]))
            except Exception as err:
                if _lost_worker(err) and job.get("requeued", 0) < MAX_REQUEUES:
                    job["requeued"] = job.get("requeued", 0) + 1
                    self.submit(job)
                    continue
                return job, partial(_raise, err)

    def close(self) -> None:
        for ref in self.pending:
            self.ray.cancel(ref, force=True)
        self.ray.shutdown()
