"""Atomic, verified checkpoints: a folder written aside, checked by hashes, swapped in.

A checkpoint holds JSON state, numpy arrays, SB3 model zips and copies of the logs. It is
written to ``checkpoint.tmp`` and renamed over ``checkpoint`` only when complete, so a
SIGKILL leaves either the old checkpoint or the new one. ``manifest.json`` lists the
sha256 of every file; loading refuses any file that does not match.
"""

from __future__ import annotations

import csv
import hashlib
import io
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

from rein2_tiers.errors import AgentFileError, CheckpointError, TrainingInterrupted
from rein2_tiers.prepared import check_zip_sizes
from rein2_tiers.rundir import check_intact, file_event, open_new
from rein2_tiers.training.recorder import MetaStepLog
from rein2_tiers.training.state import StopSignals

MANIFEST = "manifest.json"
REQUIRED = ("state.json", "arrays.npz")
_SHA256 = re.compile(r"[0-9a-f]{64}")


CHUNK = 1 << 20
MAX_JSON = 512 << 20
"""Largest ``state.json`` / ``manifest.json`` read (a long run's state is a few MB)."""


def _sha256(path: Path) -> str:
    """The file's sha256, read in chunks: a large checkpoint file never sits in memory whole."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def _read_json_bytes(folder: Path, rel: str) -> bytes:
    path = folder / rel
    size = path.stat().st_size
    if size > MAX_JSON:
        raise CheckpointError(f"checkpoint {folder}: {rel} is {size:,} bytes; at most {MAX_JSON:,}")
    return path.read_bytes()


def _check_npz(folder: Path) -> None:
    """Refuse an ``arrays.npz`` whose members could allocate more than the file holds.

    ``np.savez`` stores members uncompressed, so each member's array (its ``.npy`` header's shape
    times the item size) fits in the member, and the members in the file; anything else is refused
    before numpy allocates the array its header claims.
    """
    path = folder / "arrays.npz"
    on_disk = path.stat().st_size
    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
            if sum(i.file_size for i in infos) > on_disk:
                raise CheckpointError(f"checkpoint {folder}: arrays.npz declares more bytes than it holds")
            for info in infos:
                if info.compress_type != zipfile.ZIP_STORED:
                    raise CheckpointError(
                        f"checkpoint {folder}: arrays.npz member {info.filename} is compressed "
                        "(checkpoints store arrays uncompressed)"
                    )
                with archive.open(info) as member:
                    version = np.lib.format.read_magic(member)
                    read = (
                        np.lib.format.read_array_header_1_0
                        if version == (1, 0)
                        else np.lib.format.read_array_header_2_0
                    )
                    shape, _, dtype = read(member)
                    if dtype.hasobject:
                        raise ValueError("object arrays need pickle")
                    nbytes = int(np.prod(shape, dtype=object)) * dtype.itemsize
                if nbytes > info.file_size:
                    raise CheckpointError(
                        f"checkpoint {folder}: arrays.npz member {info.filename} claims {nbytes:,} bytes "
                        f"in {info.file_size:,}"
                    )
    except CheckpointError:
        raise
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        why = (
            "not plain arrays: reading it would unpickle objects, which is refused"
            if "pickle" in str(err)
            else str(err)
        )
        raise CheckpointError(f"checkpoint {folder} cannot be read (arrays.npz: {why})") from None


def save_checkpoint(
    folder: Path,
    state: dict[str, Any],
    arrays: dict[str, np.ndarray],
    save_models: dict[str, Any],
    logs: dict[str, Path],
) -> None:
    """Write a checkpoint; ``save_models`` maps a name to a callable ``save(path)``.

    Only inside the run directory this process locked: a deleted run directory is not recreated,
    and a symbolic link planted at ``checkpoint.tmp`` is removed, never written through.
    """
    check_intact(folder.parent)
    tmp = folder.with_name(folder.name + ".tmp")
    if tmp.is_symlink():
        tmp.unlink()
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    (tmp / "models").mkdir()
    (tmp / "logs").mkdir()
    with open_new(tmp / "state.json") as f:
        f.write(json.dumps(state))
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
    file_event("checkpoint_writing")
    check_intact(folder.parent)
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
        manifest = Manifest.model_validate_json(_read_json_bytes(folder, MANIFEST)).root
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
        state = CheckpointState.model_validate_json(_read_json_bytes(folder, "state.json")).model_dump()
    except ValidationError as err:
        raise CheckpointError(f"checkpoint {folder} has an invalid state.json: {_why(err)}") from None
    _check_npz(folder)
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
        if rel.endswith(".zip"):
            with zipfile.ZipFile(folder / rel) as archive:
                try:
                    check_zip_sizes(archive, folder / rel)
                except AgentFileError as err:
                    raise CheckpointError(f"checkpoint {folder} is refused: {err}") from None
    return folder, state, arrays


def check_meta_log(folder: Path, text: str | None, meta_steps: int, rewards: dict[str, list[float]]) -> None:
    """Refuse a checkpoint whose meta-step log does not hold exactly its ``meta_steps``.

    Rows count meta-steps in equal increments (``n_envs`` copies per SB3 step), the last row is the
    checkpoint's meta-step, and every node's reward list has one entry per row: a truncated (or
    padded) ``logs/meta_steps.csv`` or ``state.json`` ``log`` would make the resumed run's log lie.
    """
    if text is None:
        if meta_steps > 0:
            raise CheckpointError(f"checkpoint {folder} lacks logs/meta_steps.csv")
        return
    rows = list(csv.reader(io.StringIO(text)))[1:]
    try:
        steps = [int(row[0]) for row in rows]
    except (ValueError, IndexError):
        raise CheckpointError(f"checkpoint {folder} has a malformed logs/meta_steps.csv") from None
    step = steps[0] if steps else 0
    if steps != [step * (i + 1) for i in range(len(steps))] or (steps[-1] if steps else 0) != meta_steps:
        raise CheckpointError(
            f"checkpoint {folder}: logs/meta_steps.csv holds {len(steps)} rows up to meta-step "
            f"{steps[-1] if steps else 0}, not the checkpoint's {meta_steps} meta-steps (truncated?)"
        )
    for node, values in rewards.items():
        if len(values) != len(steps):
            raise CheckpointError(
                f"checkpoint {folder}: its log holds {len(values)} rewards of {node!r} for {len(steps)} "
                "logged meta-steps (truncated?)"
            )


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
