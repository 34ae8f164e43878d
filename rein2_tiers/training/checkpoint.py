"""Atomic, verified checkpoints: a folder written aside, checked by hashes, swapped in.

A checkpoint holds JSON state, numpy arrays, SB3 model zips and copies of the logs. It is
written to ``checkpoint.tmp`` and renamed over ``checkpoint`` only when complete, so a
SIGKILL leaves either the old checkpoint or the new one. ``manifest.json`` lists the
sha256 of every file; loading refuses any file that does not match.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import zipfile
from collections.abc import Callable
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, RootModel, ValidationError, field_validator
from stable_baselines3.common.callbacks import BaseCallback

from rein2_tiers.errors import CheckpointError, TrainingInterrupted
from rein2_tiers.training.recorder import MetaStepLog
from rein2_tiers.training.state import StopSignals

MANIFEST = "manifest.json"
REQUIRED = ("state.json", "arrays.npz")
_SHA256 = re.compile(r"[0-9a-f]{64}")


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def save_checkpoint(
    folder: Path,
    state: dict[str, Any],
    arrays: dict[str, np.ndarray],
    save_models: dict[str, Any],
    logs: dict[str, Path],
) -> None:
    """Write a checkpoint; ``save_models`` maps a name to a callable ``save(path)``."""
    tmp = folder.with_name(folder.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    (tmp / "models").mkdir(parents=True)
    (tmp / "logs").mkdir()
    (tmp / "state.json").write_text(json.dumps(state))
    # numpy would take an array of that name for its flag and silently not save it.
    if "allow_pickle" in arrays:
        raise ValueError("checkpoint array name 'allow_pickle' is reserved by np.savez")
    np.savez(tmp / "arrays.npz", allow_pickle=True, **arrays)  # numpy's default, made explicit
    for name, save in save_models.items():
        save(tmp / "models" / f"{name}.zip")
    for name, src in logs.items():
        if src.exists():
            shutil.copyfile(src, tmp / "logs" / name)
    files = sorted(p for p in tmp.rglob("*") if p.is_file())
    manifest = {str(p.relative_to(tmp)): _sha256(p) for p in files}
    (tmp / MANIFEST).write_text(json.dumps(manifest, indent=1))
    old = folder.with_name(folder.name + ".old")
    if folder.exists():
        shutil.rmtree(old, ignore_errors=True)
        folder.rename(old)
    tmp.rename(folder)
    shutil.rmtree(old, ignore_errors=True)


class Manifest(RootModel[dict[str, str]]):
    """``manifest.json``: relative file path -> sha256; it must list every file, and the required ones."""

    @field_validator("root")
    @classmethod
    def _files(cls, files: dict[str, str]) -> dict[str, str]:
        missing = [name for name in REQUIRED if name not in files]
        if missing:
            raise ValueError(f"it does not list {', '.join(missing)}")
        for rel, digest in files.items():
            parts = PurePosixPath(rel).parts
            if not parts or rel.startswith("/") or ".." in parts or rel == MANIFEST:
                raise ValueError(f"it lists the path {rel!r}, which is not a file of the checkpoint")
            if not _SHA256.fullmatch(digest):
                raise ValueError(f"the hash of {rel} is not a sha256 hex digest")
        return files


class CheckpointState(BaseModel):
    """The fields of ``state.json`` every checkpoint has; the trainer validates the rest.

    Deliberately small: the per-field model of the trainer's state belongs with the trainer.
    """

    model_config = ConfigDict(extra="allow", strict=True)

    fingerprint: str = Field(pattern=r"^[0-9a-f]{64}$")
    meta_steps: int = Field(ge=0)


def _why(err: ValidationError) -> str:
    first = err.errors()[0]
    where = ".".join(str(p) for p in first["loc"])
    return f"{where}: {first['msg']}" if where else first["msg"].removeprefix("Value error, ")


def load_checkpoint(folder: Path) -> tuple[Path, dict[str, Any], dict[str, np.ndarray]]:
    """Verify and read a checkpoint: (the folder read, state, arrays); models stay in it.

    Raises CheckpointError, and changes nothing, when the manifest is unreadable, invalid or
    incomplete (an empty one included), a file is missing, altered or unlisted, ``state.json``
    is not an object with a valid fingerprint and step count, or ``arrays.npz`` cannot be read
    without unpickling.
    """
    if not folder.is_dir():
        old = folder.with_name(folder.name + ".old")
        if old.is_dir():  # killed between the two renames: the previous checkpoint is complete
            folder = old
        else:
            raise CheckpointError(f"no checkpoint at {folder}")
    try:
        manifest = Manifest.model_validate_json((folder / MANIFEST).read_bytes()).root
    except OSError as err:
        raise CheckpointError(f"checkpoint {folder} has no readable manifest ({err.strerror})") from None
    except ValidationError as err:
        raise CheckpointError(f"checkpoint {folder} has an invalid manifest: {_why(err)}") from None
    for rel, digest in manifest.items():
        path = folder / rel
        if not path.is_file() or _sha256(path) != digest:
            raise CheckpointError(f"checkpoint {folder} is corrupt: {rel} is missing or altered")
    unlisted = sorted(
        str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() and p.name != MANIFEST
    )
    unlisted = [rel for rel in unlisted if rel not in manifest]
    if unlisted:
        raise CheckpointError(f"checkpoint {folder} is corrupt: {unlisted[0]} is not in its manifest")
    try:
        state = CheckpointState.model_validate_json((folder / "state.json").read_bytes()).model_dump()
    except ValidationError as err:
        raise CheckpointError(f"checkpoint {folder} has an invalid state.json: {_why(err)}") from None
    try:
        with np.load(folder / "arrays.npz") as data:
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        why = (
            "not plain arrays: reading it would unpickle objects, which is refused"
            if "pickle" in str(err)
            else str(err)
        )
        raise CheckpointError(f"checkpoint {folder} cannot be read (arrays.npz: {why})") from None
    for rel in manifest:
        if rel.endswith(".zip") and not zipfile.is_zipfile(folder / rel):
            raise CheckpointError(f"checkpoint {folder} is corrupt: {rel} is not a zip file")
    return folder, state, arrays


def split_arrays(tree: Any, prefix: str = "") -> tuple[Any, dict[str, np.ndarray]]:
    """Replace every numpy array in a nested dict/list by ``{"__array__": key}``; return the arrays.

    ``get_state()`` results mix JSON values and arrays; this is how they become ``state.json``
    plus ``arrays.npz`` (and :func:`join_arrays` the way back).
    """
    arrays: dict[str, np.ndarray] = {}

    def walk(node: Any, path: str) -> Any:
        if isinstance(node, np.ndarray):
            arrays[path] = node
            return {"__array__": path}
        if isinstance(node, dict):
            return {k: walk(v, f"{path}/{k}") for k, v in node.items()}
        if isinstance(node, list | tuple):
            return [walk(v, f"{path}/{i}") for i, v in enumerate(node)]
        return node

    return walk(tree, prefix), arrays


def join_arrays(tree: Any, arrays: dict[str, np.ndarray]) -> Any:
    """The inverse of :func:`split_arrays`."""
    if isinstance(tree, dict):
        if set(tree) == {"__array__"}:
            return arrays[tree["__array__"]]
        return {k: join_arrays(v, arrays) for k, v in tree.items()}
    if isinstance(tree, list):
        return [join_arrays(v, arrays) for v in tree]
    return tree


class Checkpoints(BaseCallback):
    """Saves a checkpoint once ``log.meta_steps`` has crossed a multiple of ``every``; honours stop signals.

    Checked at the start of every rollout (after the previous rollout's update, a clean point:
    the rollout buffer is empty) when ``in_rollouts``, and after every block, so one ``learn()``
    can span the whole run; and once at the end. A stop requested by ``stop`` (SIGINT/SIGTERM)
    is honoured at the next such point: a checkpoint there, then ``TrainingInterrupted``.
    """

    def __init__(
        self,
        every: int,
        log: MetaStepLog,
        save: Callable[[], None],
        *,
        stop: StopSignals | None = None,
        in_rollouts: bool = True,
        run_dir: str = ".",
    ) -> None:
        super().__init__()
        self.every, self.log, self.save = every, log, save
        self.stop, self.in_rollouts, self.run_dir = stop, in_rollouts, run_dir
        self.next = (log.meta_steps // every + 1) * every
        self._saved_at = log.meta_steps if log.meta_steps > 0 else -1  # a resumed run starts saved

    def maybe(self) -> None:
        if self.log.meta_steps >= self.next:
            self._save()

    def final(self) -> None:
        if self._saved_at != self.log.meta_steps:
            self._save()

    def stop_if_requested(self) -> None:
        """At a safe point: if a stop signal came, save (unless just saved) and raise TrainingInterrupted."""
        if self.stop is None or self.stop.signum is None:
            return
        self.final()
        raise TrainingInterrupted(self.stop.signum, self.run_dir, self.log.meta_steps)

    def _save(self) -> None:
        self.save()
        self._saved_at = self.log.meta_steps
        self.next = (self.log.meta_steps // self.every + 1) * self.every

    def _on_rollout_start(self) -> None:
        if self.in_rollouts:
            self.maybe()
            self.stop_if_requested()

    def _on_step(self) -> bool:
        return True
