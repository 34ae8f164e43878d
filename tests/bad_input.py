"""The bad-input harness shared by ``test_bad_input*.py``: a case is argv + the text of its one stderr line.

Each case builds its input in a fresh folder next to a copy of a finished run (``{run}``) and a
second finished run (``sibling``: outside any run directory the case names), runs the CLI
in-process, and asserts the exit code, that stderr is one line naming the culprit (no
traceback), and that nothing under the folder changed: every file's sha256, every folder and
every symbolic link's target, before and after.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import tiny_dict

from rein2_tiers import cli
from rein2_tiers.config import parse_config
from rein2_tiers.run import train
from rein2_tiers.rundir import RunLock

READ_ONLY = Path("/sys/rein2-out")  # not creatable even by root


@dataclass
class Case:
    """argv (``{dir}``, ``{run}``, ``{cfg}``, ``{zip}``, ``{root}`` filled in), the text stderr must hold,
    and the exit code."""

    argv: list[str]
    expect: str
    prepare: Callable[[Path, Path], None] | None = None
    code: int = 2


def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished tiny run (8 meta-steps, checkpoints every 4): each case works on copies of it."""
    out = tmp_path_factory.mktemp("finished")
    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=4)
    return train(parse_config(data), out_dir=out).run_dir


def write_config(folder: Path, change: Callable[[dict[str, Any]], Any] | None = None) -> Path:
    data = copy.deepcopy(tiny_dict())
    data["train"].update(meta_steps=8, checkpoint_every=4)
    if change is not None:
        change(data)
    path = folder / "c.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def meta(d: dict[str, Any]) -> dict[str, Any]:
    node: dict[str, Any] = d["hierarchy"]["nodes"][0]
    return node


def meta_kwargs(**kwargs: Any) -> Callable[[dict[str, Any]], Any]:
    return lambda d: meta(d)["learner"]["kwargs"].update(kwargs)


def leaf_kwargs(**kwargs: Any) -> Callable[[dict[str, Any]], Any]:
    return lambda d: d["hierarchy"]["nodes"][1]["learner"].setdefault("kwargs", {}).update(kwargs)


def text(content: str | bytes) -> Callable[[Path, Path], None]:
    def prepare(folder: Path, run: Path) -> None:
        path = folder / "c.yaml"
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)

    return prepare


def config(change: Callable[[dict[str, Any]], Any]) -> Callable[[Path, Path], None]:
    return lambda folder, run: write_config(folder, change) and None


def bomb() -> str:
    lines = ['a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for i in range(1, 9):
        lines.append(f"{chr(97 + i)}: &{chr(97 + i)} [" + ", ".join([f"*{chr(96 + i)}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def state(edit: Callable[[dict[str, Any]], Any]) -> Callable[[Path, Path], None]:
    """Edit the run's checkpoint state.json and fix its hash in the manifest: valid manifest, bad content."""

    def prepare(folder: Path, run: Path) -> None:
        ckpt = run / "checkpoint"
        data = json.loads((ckpt / "state.json").read_text())
        result = edit(data)
        (ckpt / "state.json").write_text(json.dumps(result if isinstance(result, list) else data))
        rehash(ckpt)

    return prepare


def rehash(ckpt: Path) -> None:
    manifest = json.loads((ckpt / "manifest.json").read_text())
    for rel in manifest:
        manifest[rel] = hashlib.sha256((ckpt / rel).read_bytes()).hexdigest()
    (ckpt / "manifest.json").write_text(json.dumps(manifest))


def checkpoint_file(rel: str, content: bytes, fix_hash: bool = True) -> Callable[[Path, Path], None]:
    def prepare(folder: Path, run: Path) -> None:
        (run / "checkpoint" / rel).write_bytes(content)
        if fix_hash and rel != "manifest.json":
            rehash(run / "checkpoint")

    return prepare


def hold_lock(folder: Path, run: Path) -> None:
    _HELD.append(RunLock(run).acquire())  # a second open of the lock file conflicts, even in-process


def no_checkpoint(folder: Path, run: Path) -> None:
    shutil.rmtree(run / "checkpoint")


def file(name: str, content: bytes) -> Callable[[Path, Path], None]:
    def prepare(folder: Path, run: Path) -> None:
        (folder / name).write_bytes(content)
        write_config(folder)

    return prepare


def zip_without_data(folder: Path, run: Path) -> None:
    import zipfile

    with zipfile.ZipFile(folder / "agent.zip", "w") as z:
        z.writestr("hello.txt", "hi")


TRAIN = ["train", "{cfg}", "--out", "{dir}/out"]
RESUME = ["train", "{cfg}", "--resume", "{run}"]
EVAL = ["evaluate", "{zip}", "--env", "CartPole-v1", "--episodes", "2"]
N0 = "hierarchy.nodes[0].learner"
N1 = "hierarchy.nodes[1].learner"


def tree(folder: Path) -> dict[str, str]:
    """Every file's sha256 (streamed), every folder and every symbolic link's target under ``folder``."""
    out: dict[str, str] = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = Path(root) / name
            rel = str(path.relative_to(folder))
            if path.is_symlink():
                out[rel] = "link -> " + os.readlink(path)
            elif path.is_dir():
                out[rel] = "folder"
            elif not path.is_file():  # a FIFO or a device: opening it could block
                out[rel] = f"special {path.stat().st_mode:o}"
            else:
                digest = hashlib.sha256()
                with open(path, "rb") as f:
                    while chunk := f.read(1 << 20):
                        digest.update(chunk)
                out[rel] = digest.hexdigest()
    return out


_HELD: list[RunLock] = []


def run_case(case: Case, finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Run one case and assert its exit code, its one stderr line and the unchanged tree."""
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    shutil.copytree(finished, tmp_path / "sibling")  # another run, outside the one the case names
    if "{run}" in case.argv:
        (run / "result.json").unlink()  # an unfinished run
    cfg_dir = tmp_path / "cfg"
    cfg_dir.mkdir()
    write_config(cfg_dir)
    if case.prepare is not None:
        case.prepare(cfg_dir, run)
    argv = [
        a.replace("{cfg}", str(cfg_dir / "c.yaml"))
        .replace("{dir}", str(cfg_dir))
        .replace("{run}", str(run))
        .replace("{root}", str(tmp_path))
        .replace("{zip}", str(run / "prepared" / "inner.zip"))
        for a in case.argv
    ]
    before = tree(tmp_path)
    try:
        code = cli.main(argv)
        after = tree(tmp_path)
    finally:
        while _HELD:
            _HELD.pop().release()
    err = capsys.readouterr().err.strip()
    assert code == case.code, err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    assert case.expect in err, err
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert not changed, changed
