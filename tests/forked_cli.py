"""Many ``python -m rein2_tiers.cli ...`` processes for the price of one interpreter start.

    python tests/forked_cli.py jobs.json

``jobs.json``: a list of ``{"argv": [...], "env": {...}, "stdout": path, "stderr": path}``. This
process imports what every ``rein2 train`` imports first (torch, Stable-Baselines3, the package's
training path: ~5 s of CPU per interpreter), then forks one child per job, all at once. A child
takes the job's environment and output files and runs the CLI exactly as ``python -m`` does
(``rein2_tiers.cli.main`` with its exit code; a signal it gets, an uncaught exception end it as
they end a fresh interpreter). The parent waits for them all and prints their exit codes as a JSON list,
``Popen.returncode``-style (``-9`` for a SIGKILL). tests/test_signals.py starts its ten kills so.
"""

from __future__ import annotations

import json
import os
import sys

# The heavy imports the children share: torch and SB3 (~3 s of CPU), and what a run's first
# optimizer step and progress bar import after them (~2 s more: torch._dynamo, sympy, rich).
import rich.progress  # noqa: F401
import stable_baselines3  # noqa: F401
import sympy  # noqa: F401
import torch
import torch._dynamo
import torch.optim  # noqa: F401

import rein2_tiers.run  # noqa: F401


def _fork_all(jobs: list[dict[str, object]]) -> dict[str, object] | None:
    """Fork a child per job; in a child, return its job; in the parent, wait and return None."""
    pids = []
    for job in jobs:
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            return job
        pids.append(pid)
    codes = [os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) for pid in pids]
    print(json.dumps(codes))
    return None


def _become(job: dict[str, object]) -> None:
    """The child's environment, argv and stdout / stderr files, as a fresh launch would have them."""
    os.environ.update(job["env"])  # type: ignore[arg-type]
    for fd, key in ((1, "stdout"), (2, "stderr")):
        out = os.open(str(job[key]), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(out, fd)
        os.close(out)
    sys.argv = ["rein2", *job["argv"]]  # type: ignore[misc]


if __name__ == "__main__":
    with open(sys.argv[1]) as f:
        mine = _fork_all(json.load(f))
    if mine is not None:
        _become(mine)
        from rein2_tiers.cli import main

        sys.exit(main())
