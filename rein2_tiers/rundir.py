"""Run directories: created atomically, one writer at a time, finished only with ``result.json``.

- **Created atomically.** ``create_run_dir`` tries ``name``, ``name_1``, ``name_2`` ... with
  ``mkdir`` (which fails if the folder exists), so runs started at the same moment with the
  same ``--out`` get distinct directories and an old run is never overwritten.
- **One writer.** ``RunLock`` holds an exclusive ``flock`` on ``run_dir/.lock`` (which also
  records the owner's pid). The kernel drops the lock when its process dies, however it
  dies, so a lock file left by a killed run is stale and taken over; a live owner refuses
  a second ``train --resume`` with its pid.
- **Finished.** A run is finished only when ``result.json`` exists; the trainer writes it
  last, atomically (``write_json_atomic``). A directory without it is unfinished, even if
  ``prepared/`` holds zips. ``--resume`` on a finished run says so and changes nothing, unless
  it asks for more meta-steps (then the run is extended, unfinished until it ends again).
"""

from __future__ import annotations

import fcntl
import json
import os
import shlex
import shutil
import signal
from pathlib import Path
from types import TracebackType
from typing import Any

from rein2_tiers.errors import ConfigError, RunDirError

LOCK = ".lock"
RESULT = "result.json"
CHECKPOINT = "checkpoint"
MAX_SIBLINGS = 10_000


SIGNAL_AT = "REIN2_SIGNAL_AT"
"""Test hook (tests/test_signals.py): ``REIN2_SIGNAL_AT=<event>:<SIGNAL>`` makes the process send
itself that signal at that file event of a run's life (:data:`EVENTS`). Unset, it does nothing."""
EVENTS = ("run_dir_created", "config_written", "checkpoint_writing", "export")


def file_event(name: str) -> None:
    """Mark a moment of a run's life; the :data:`SIGNAL_AT` test hook may signal the process here."""
    spec = os.environ.get(SIGNAL_AT)
    if spec and spec.partition(":")[0] == name:
        os.kill(os.getpid(), signal.Signals[spec.partition(":")[2]])


def open_new(path: Path, mode: str = "w") -> Any:
    """``open(path, mode)`` that never writes through a symbolic link planted at ``path``."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC
    flags |= os.O_APPEND if mode.startswith("a") else os.O_TRUNC
    try:
        fd = os.open(path, flags, 0o644)
    except OSError:
        if os.path.islink(path):
            raise RunDirError(f"{path} is a symbolic link; rein2 does not write through links") from None
        raise
    return os.fdopen(fd, mode, newline="" if "b" not in mode else None)


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``path`` so that a reader (or a kill) sees the old file or the whole new one."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open_new(tmp) as f:
        f.write(json.dumps(data, indent=2))
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def inside(run_dir: Path, path: Path) -> Path:
    """``path``, after checking that it resolves to a place inside ``run_dir`` (else RunDirError)."""
    root = run_dir.resolve()
    target = path.resolve()
    if target != root and root not in target.parents:
        raise RunDirError(f"{path} resolves to {target}, outside the run directory {root}; refused")
    return path


def check_run_paths(run_dir: Path, nodes: list[str]) -> None:
    """Every per-node file a run writes (``prepared/<id>.zip``, ``models/<id>.zip``, ``sb3/<id>/``)
    resolves inside ``run_dir``: node ids are names (``config.schema.check_node_id``), and this is
    the second line of defence for ids built through the API."""
    for node in nodes:
        for rel in (f"prepared/{node}.zip", f"models/{node}.zip", f"sb3/{node}/progress.csv"):
            inside(run_dir, run_dir / rel)


def check_no_links(run_dir: Path) -> None:
    """Refuse a run directory holding a symbolic link anywhere: rein2 writes only its own files."""
    for folder, dirs, files in os.walk(run_dir):
        for name in (*dirs, *files):
            path = Path(folder) / name
            if path.is_symlink():
                raise RunDirError(
                    f"{path} is a symbolic link; rein2 does not write through links (remove it)"
                )


def is_finished(run_dir: Path) -> bool:
    return (run_dir / RESULT).is_file()


def _mkdir_base(base: Path, label: str) -> None:
    for folder in (base, *base.parents):
        if folder.exists() and not folder.is_dir():
            where = "" if folder == base else f" (in {str(base)!r})"
            raise ConfigError(label, f"{str(folder)!r} is a file, not a folder{where}")
    try:
        base.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ConfigError(label, f"cannot create folder {str(base)!r}: {err.strerror}") from None


def create_run_dir(base: Path, name: str, label: str = "train.out_dir") -> Path:
    """``base/name``, or the first free ``base/name_<n>``; made with one atomic ``mkdir``."""
    _mkdir_base(base, label)
    for n in range(MAX_SIBLINGS):
        path = base / (name if n == 0 else f"{name}_{n}")
        try:
            path.mkdir()
        except FileExistsError:
            continue
        except OSError as err:
            raise ConfigError(
                label, f"cannot create the run directory {str(path)!r}: {err.strerror}"
            ) from None
        file_event("run_dir_created")
        return path
    raise ConfigError(label, f"{base} already holds {MAX_SIBLINGS} runs named {name!r}")


def remove_empty_run_dir(run_dir: Path) -> None:
    """Undo ``create_run_dir`` when the run could not start: only if nothing but the lock is in it."""
    try:
        (run_dir / LOCK).unlink(missing_ok=True)
        run_dir.rmdir()
    except OSError:
        pass  # something else is in it now: leave it


def lock_owner(run_dir: Path) -> int | None:
    """The pid of the process that holds ``run_dir``'s lock, or None if nobody does."""
    try:
        fd = os.open(run_dir / LOCK, os.O_RDONLY)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return _read_pid(fd)
    finally:
        os.close(fd)
    return None


def _read_pid(fd: int) -> int:
    text = os.pread(fd, 64, 0).decode(errors="replace").strip()
    return int(text) if text.isdigit() else -1


_HELD: dict[Path, RunLock] = {}
"""The run directories this process holds, by resolved path (for :func:`check_intact`)."""


def check_intact(run_dir: Path) -> None:
    """Before writing into ``run_dir``: it is still the directory this process locked, with its lock.

    A run directory deleted (or replaced) mid-run stops the run instead of being silently recreated
    without its config, logs and lock. No-op for a directory this process holds no lock on.
    """
    lock = _HELD.get(run_dir.resolve()) or _HELD.get(run_dir.absolute())
    if lock is None and not run_dir.is_dir():
        raise RunDirError(f"run directory {run_dir} was deleted during the run; stopped")
    if lock is not None:
        lock.check_intact()


class RunLock:
    """Exclusive ownership of a run directory, held from ``acquire`` to ``release``."""

    def __init__(self, run_dir: Path) -> None:
        self.run_dir = run_dir
        self.path = run_dir / LOCK
        self._fd: int | None = None
        self._found: bytes | None = None  # a stale lock file's bytes (its owner died), kept on refusal
        self._leave = False

    def acquire(self) -> RunLock:
        while True:
            existed = os.path.lexists(self.path)
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
            except OSError as err:
                why = "it is a symbolic link" if self.path.is_symlink() else err.strerror
                raise RunDirError(f"cannot lock run directory {self.run_dir}: {self.path}: {why}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                owner = _read_pid(fd)
                os.close(fd)
                who = f"pid {owner}" if owner > 0 else "another process"
                raise RunDirError(
                    f"run directory {self.run_dir} is in use by {who} (lock {self.path}); "
                    "one rein2 process writes a run at a time"
                ) from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # the previous owner removed the file between our open and flock
                os.close(fd)
                continue
            self._found = os.pread(fd, 64, 0) if existed else None
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
            self._fd = fd
            _HELD[self.run_dir.resolve()] = self
            return self

    def check_intact(self) -> None:
        """Raise RunDirError if the run directory (or its lock) was deleted or replaced meanwhile."""
        if self._fd is None:
            return
        held = os.fstat(self._fd)
        try:
            now = os.stat(self.path, follow_symlinks=False)
        except OSError:
            now = None
        if now is None or (now.st_ino, now.st_dev) != (held.st_ino, held.st_dev):
            raise RunDirError(
                f"run directory {self.run_dir} was deleted or replaced during the run; "
                "stopped (nothing is written outside it)"
            )

    def leave_as_found(self) -> None:
        """On release, put back the lock file as it was found (a refused resume touches nothing)."""
        self._leave = True

    def release(self) -> None:
        if self._fd is None:
            return
        _HELD.pop(self.run_dir.resolve(), None)
        try:
            if os.stat(self.path, follow_symlinks=False).st_ino == os.fstat(self._fd).st_ino:
                if self._leave and self._found is not None:
                    os.ftruncate(self._fd, 0)
                    os.pwrite(self._fd, self._found, 0)
                else:
                    self.path.unlink()
        except OSError:
            pass  # deleted or replaced meanwhile: not ours to remove
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> RunLock:
        return self.acquire()

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.release()


def check_resumable(run_dir: Path) -> None:
    """Refuse ``--resume`` on something that is not a run directory."""
    if not run_dir.is_dir():
        raise ConfigError("--resume", f"no run directory at {run_dir}")


def has_checkpoint(run_dir: Path) -> bool:
    """Whether ``run_dir`` holds a complete checkpoint (``checkpoint``, or ``checkpoint.old`` after a
    kill between the two renames of a checkpoint swap)."""
    return any((run_dir / name / "manifest.json").is_file() for name in (CHECKPOINT, CHECKPOINT + ".old"))


def never_checkpointed(run_dir: Path) -> bool:
    """Whether a run stopped before its first checkpoint: none (complete) and no export either.

    Such a run is started afresh by ``--resume``. A run that exported (``prepared/``, ``models/``)
    but lost its checkpoint is not: its checkpoint was removed, and ``--resume`` says so.
    """
    return not has_checkpoint(run_dir) and not any(
        (run_dir / name).exists() for name in ("prepared", "models", RESULT)
    )


RUN_OUTPUTS = (
    "meta_steps",
    "sb3",
    "prepared",
    "models",
    CHECKPOINT + ".tmp",
    CHECKPOINT,
    CHECKPOINT + ".old",
)
"""What a run writes besides ``config.json``, ``.lock`` and ``result.json``."""


def clear_outputs(run_dir: Path) -> None:
    """Remove what a run that never reached its first checkpoint wrote (it starts afresh in place)."""
    for name in RUN_OUTPUTS:
        path = run_dir / name
        if path.is_symlink() or path.is_file():
            path.unlink()
        elif path.is_dir():
            shutil.rmtree(path)


def remove_unstarted_run_dir(run_dir: Path) -> None:
    """Undo a new run that was refused before its first checkpoint: its own files, then the folder."""
    try:
        clear_outputs(run_dir)
        for name in ("config.json", RESULT):
            (run_dir / name).unlink(missing_ok=True)
        for tmp in run_dir.glob(".*.tmp"):
            tmp.unlink()
    except OSError:
        return
    remove_empty_run_dir(run_dir)


def finished_steps(run_dir: Path) -> int | None:
    """The meta-steps of a finished run (from ``result.json``), or None if the run is unfinished."""
    if not is_finished(run_dir):
        return None
    try:
        steps = json.loads((run_dir / RESULT).read_text())["meta_steps"]
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise RunDirError(f"{run_dir / RESULT} is unreadable ({type(err).__name__}: {err})") from None
    if not isinstance(steps, int):
        raise RunDirError(f"{run_dir / RESULT} is unreadable (meta_steps is {steps!r})")
    return steps


def unfinished_note(path: Path) -> str | None:
    """For ``prepared/<leaf>.zip`` inside a run without ``result.json``: say that run is unfinished."""
    run_dir = path.resolve().parent.parent
    if path.resolve().parent.name != "prepared" or is_finished(run_dir):
        return None
    if not (run_dir / CHECKPOINT).exists() and not (run_dir / "meta_steps").exists():
        return None
    return f"{path} comes from the unfinished run {run_dir} (no {RESULT}); it is not that run's result"


MARKERS = (RESULT, CHECKPOINT, LOCK, "config.json", "meta_steps", "prepared")
"""What a run directory holds (at least one of them, from its first checkpoint on)."""


def describe_status(run_dir: Path) -> str:
    """One paragraph for ``rein2 status``: finished (with its figures), unfinished, or in use."""
    if not run_dir.is_dir():
        raise RunDirError(f"no run directory at {run_dir}")
    if not any((run_dir / name).exists() for name in MARKERS):
        raise RunDirError(f"{run_dir} is not a rein2 run directory (it holds none of {', '.join(MARKERS)})")
    owner = lock_owner(run_dir)
    if is_finished(run_dir):
        try:
            data = json.loads((run_dir / RESULT).read_text())
            lines = [
                f"{run_dir}: finished, {data['meta_steps']} meta-steps, {data['inner_steps']} inner-env steps"
            ]
            for leaf, r in data["leaves"].items():
                lines.append(
                    f"  prepared {leaf} ({r['env_id']}): {r['mean']:.2f} ± {r['std']:.2f} -> {r['path']}"
                )
        except (OSError, ValueError, KeyError, TypeError) as err:
            raise RunDirError(f"{run_dir / RESULT} is unreadable ({type(err).__name__}: {err})") from None
        return "\n".join(lines)
    if owner is not None:
        return f"{run_dir}: unfinished, being trained now by pid {owner}"
    state = run_dir / CHECKPOINT / "state.json"
    if state.is_file():
        try:
            steps = json.loads(state.read_text()).get("meta_steps", "?")
        except (OSError, ValueError, AttributeError):
            steps = "?"
        return (
            f"{run_dir}: unfinished (no {RESULT}); last checkpoint at meta-step {steps}; "
            f"continue it with: rein2 train {'' if (run_dir / 'config.json').is_file() else 'CONFIG '}"
            f"--resume {shlex.quote(str(run_dir))}"
        )
    return f"{run_dir}: unfinished (no {RESULT}) and no checkpoint yet: nothing to resume"
