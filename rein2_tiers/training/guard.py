"""What ``train()`` checks around a run so that every failure is one line and touches nothing else.

Arguments of the Python API (a config of the wrong type, ``resume=5``), the run directory a
``--resume`` names (a rein2 run, holding no symbolic links), file-system errors during the run
(disk full, file too large, the run directory deleted) and stop signals that cut an evaluation
short: each becomes a :class:`~rein2_tiers.errors.Rein2Error` or a
:class:`~rein2_tiers.errors.TrainingInterrupted` that names the culprit.
"""

from __future__ import annotations

import errno
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from rein2_tiers.config import RunConfig, load_config, parse_config
from rein2_tiers.errors import ConfigError, EvaluationStopped, RunDirError, TrainingInterrupted
from rein2_tiers.rundir import CHECKPOINT, MARKERS, check_no_links, check_resumable

WRITE_ERRORS = {
    errno.ENOSPC: "the disk is full",
    errno.EFBIG: "a file grew past the size limit",
    errno.EDQUOT: "the disk quota is exceeded",
    errno.EROFS: "the file system is read-only",
    errno.EACCES: "permission denied",
    errno.EPERM: "operation not permitted",
    errno.EIO: "an I/O error",
    errno.ENOENT: "a file or folder vanished",
    errno.ELOOP: "a symbolic link was planted",
    errno.ENOTDIR: "a folder was replaced by a file",
}
"""OS errors a run can meet in its run directory; anything else is a bug and keeps its traceback."""


def api_config(config: Any) -> RunConfig:
    """``train()``'s ``config``: a RunConfig, a mapping (validated like YAML) or a YAML path."""
    if isinstance(config, RunConfig):
        return config
    if isinstance(config, Mapping):
        return parse_config(config)
    if isinstance(config, str | os.PathLike):
        return load_config(Path(config))
    raise ConfigError(
        "config", f"expected a RunConfig, a mapping or a YAML path, got {type(config).__name__}"
    )


def resume_dir(resume: Any) -> Path:
    """``train(resume=...)``: a folder that is a rein2 run (or empty: killed as it was made), no links."""
    if not isinstance(resume, str | os.PathLike):
        raise ConfigError("resume", f"expected a run directory path, got {type(resume).__name__}")
    run_dir = Path(resume)
    check_resumable(run_dir)
    entries = os.listdir(run_dir)
    if entries and not any(name in entries for name in MARKERS):
        raise RunDirError(f"{run_dir} is not a rein2 run directory (it holds none of {', '.join(MARKERS)})")
    check_no_links(run_dir)
    return run_dir


def checkpoint_steps(run_dir: Path) -> int | None:
    """The meta-step of ``run_dir``'s last complete checkpoint, or None."""
    for name in (CHECKPOINT, CHECKPOINT + ".old"):
        try:
            steps = json.loads((run_dir / name / "state.json").read_text())["meta_steps"]
        except (OSError, ValueError, KeyError, TypeError):
            continue
        if isinstance(steps, int):
            return steps
    return None


def stopped(cut: EvaluationStopped, run_dir: Path) -> TrainingInterrupted:
    """An evaluation cut short by a stop signal, as the run's one-line TrainingInterrupted."""
    when = {
        "export": " during export",
        "update": " during an update of a meta-learner (cut between two optimizer steps)",
    }.get(cut.phase or "", " during a meta-step (an evaluation was cut short)")
    return TrainingInterrupted(cut.signum, str(run_dir), checkpoint_steps(run_dir), when=when, cut=True)


def write_error(err: OSError, run_dir: Path) -> RunDirError | None:
    """A file-system error of the run as one line (None: not one a run can meet; a bug)."""
    if err.errno not in WRITE_ERRORS:
        return None
    if not run_dir.is_dir():
        return RunDirError(f"run directory {run_dir} was deleted during the run; stopped")
    where = f" ({err.filename})" if err.filename else ""
    return RunDirError(f"run in {run_dir} stopped: {WRITE_ERRORS[err.errno]}: {err.strerror}{where}")
