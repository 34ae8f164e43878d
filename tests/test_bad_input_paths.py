"""The bad-input table, files from elsewhere: node ids that try to be paths, run directories,
checkpoints, agent zips, planted symbolic links and config paths that are no config file. One
line, exit code 2, nothing changed — the tree checked includes a sibling finished run
(``{root}/sibling``), outside the run directory.
"""

from __future__ import annotations

import json
import os
import struct
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from bad_input import (
    EVAL,
    RESUME,
    Case,
    checkpoint_file,
    config,
    file,
    finished_run,
    hold_lock,
    meta,
    no_checkpoint,
    rehash,
    run_case,
    state,
    text,
    zip_without_data,
)
from conftest import tiny_dict

from rein2_tiers.config import load_config

ATTACK = ["train", "{cfg}", "--out", "{root}"]
"""The run directory is ``{root}/attacker``: ``../../sibling/...`` from its subfolders is the sibling run."""
NOT_A_NAME = "is not a node name: letters, digits, '_', '-' and '.' only"


def _leaf_id(node_id: str, name: str = "attacker") -> Callable[[dict[str, Any]], Any]:
    def change(d: dict[str, Any]) -> None:
        d["name"] = name
        d["hierarchy"]["nodes"][1]["id"] = node_id
        d["hierarchy"]["edges"][0]["child"] = node_id

    return change


def _meta_id(node_id: str) -> Callable[[dict[str, Any]], Any]:
    def change(d: dict[str, Any]) -> None:
        d["name"] = "attacker"
        meta(d)["id"] = node_id
        d["hierarchy"]["edges"][0]["parent"] = node_id

    return change


def declare_size(path: Path, member: str, size: int) -> None:
    """Patch ``member``'s declared inflated size in a zip (local header and central directory)."""
    raw = bytearray(path.read_bytes())
    name = member.encode()
    for signature, offset in ((b"PK\x03\x04", 22), (b"PK\x01\x02", 24)):
        start = 0
        while (at := raw.find(signature, start)) >= 0:
            name_at = at + (30 if signature == b"PK\x03\x04" else 46)
            length = struct.unpack_from("<H", raw, at + (26 if signature == b"PK\x03\x04" else 28))[0]
            if bytes(raw[name_at : name_at + length]) == name:
                struct.pack_into("<I", raw, at + offset, size)
            start = at + 4
    path.write_bytes(bytes(raw))


def _agent_claiming(member: str, size: int) -> Callable[[Path, Path], None]:
    """``{dir}/agent.zip``: the run's prepared agent whose ``member`` declares ``size`` bytes inflated."""

    def prepare(folder: Path, run: Path) -> None:
        (folder / "agent.zip").write_bytes((run / "prepared" / "inner.zip").read_bytes())
        declare_size(folder / "agent.zip", member, size)

    return prepare


def _npz_claiming(shape: tuple[int, ...]) -> Callable[[Path, Path], None]:
    """The checkpoint's ``arrays.npz`` with one more member whose header claims ``shape`` (rehashed)."""

    def prepare(folder: Path, run: Path) -> None:
        ckpt = run / "checkpoint"
        header = {"descr": "<f8", "fortran_order": False, "shape": shape}
        import io

        buf = io.BytesIO()
        np.lib.format.write_array_header_1_0(buf, header)
        with zipfile.ZipFile(ckpt / "arrays.npz", "a") as archive:
            archive.writestr("huge.npy", buf.getvalue() + b"\0" * 64)
        rehash(ckpt)

    return prepare


def _link(rel: str, target: str) -> Callable[[Path, Path], None]:
    """Replace ``run/rel`` by a symbolic link to ``target`` (relative to the case's root folder)."""

    def prepare(folder: Path, run: Path) -> None:
        path = run / rel
        if path.is_dir():
            import shutil

            shutil.rmtree(path)
        else:
            path.unlink(missing_ok=True)
        path.symlink_to(folder.parent / target)

    return prepare


def _truncate_log(rows: int) -> Callable[[Path, Path], None]:
    def prepare(folder: Path, run: Path) -> None:
        log = run / "checkpoint" / "logs" / "meta_steps.csv"
        lines = log.read_text().splitlines(keepends=True)
        log.write_text("".join(lines[: rows + 1]))
        rehash(run / "checkpoint")

    return prepare


def _pad_log(run: Path) -> None:
    log = run / "checkpoint" / "logs" / "meta_steps.csv"
    lines = log.read_text().splitlines(keepends=True)
    last = lines[-1].split(",")
    log.write_text("".join(lines) + ",".join(["9", *last[1:]]))
    rehash(run / "checkpoint")


def _claim_in_checkpoint(run: Path, size: int) -> None:
    declare_size(run / "checkpoint" / "models" / "meta.zip", "policy.pth", size)
    rehash(run / "checkpoint")


LINK = "is a symbolic link; rein2 does not write through links"

CASES: dict[str, Case] = {
    # -- node ids are names, not paths -------------------------------------------------
    "leaf id overwrites a sibling's prepared agent": Case(
        ATTACK,
        f"hierarchy.nodes[1].id: '../../sibling/prepared/inner' {NOT_A_NAME}",
        config(_leaf_id("../../sibling/prepared/inner")),
    ),
    "meta id truncates a sibling's log": Case(
        ATTACK,
        f"hierarchy.nodes[0].id: '../../sibling/meta_steps' {NOT_A_NAME}",
        config(_meta_id("../../sibling/meta_steps")),
    ),
    "absolute node id": Case(
        ATTACK, f"'/tmp/rein2-owned' {NOT_A_NAME}", config(_leaf_id("/tmp/rein2-owned"))
    ),
    "node id with a comma": Case(ATTACK, f"'a,b' {NOT_A_NAME}", config(_leaf_id("a,b"))),
    "node id with a newline": Case(ATTACK, NOT_A_NAME, config(_leaf_id("a\nb"))),
    "node id with NUL": Case(ATTACK, NOT_A_NAME, config(_leaf_id("a\0b"))),
    "node id of 300 characters": Case(ATTACK, "at most 64 characters", config(_leaf_id("x" * 300))),
    "node id starting with a dot": Case(ATTACK, f"'.lock' {NOT_A_NAME}", config(_leaf_id(".lock"))),
    "node id ..": Case(ATTACK, f"'..' {NOT_A_NAME}", config(_leaf_id(".."))),
    "edge naming a path": Case(
        ATTACK,
        f"hierarchy.edges[0].child: '../x' {NOT_A_NAME}",
        config(lambda d: d["hierarchy"]["edges"][0].update(child="../x")),
    ),
    # -- symbolic links planted in the run directory (on --resume) ----------------------
    "progress.csv is a link": Case(
        RESUME, LINK, _link("meta_steps/progress.csv", "sibling/meta_steps/progress.csv")
    ),
    ".lock is a link": Case(RESUME, LINK, _link(".lock", "sibling/config.json")),
    "checkpoint.tmp is a link": Case(RESUME, LINK, _link("checkpoint.tmp", "sibling/checkpoint")),
    "prepared zip is a link": Case(RESUME, LINK, _link("prepared/inner.zip", "sibling/prepared/inner.zip")),
    "sb3 folder is a link": Case(RESUME, LINK, _link("sb3", "sibling/sb3")),
    "resume a folder that is no run": Case(
        ["train", "{cfg}", "--resume", "{dir}"], "is not a rein2 run directory"
    ),
    # -- truncated logs, bounded members -----------------------------------------------
    "checkpoint log CSV truncated": Case(
        RESUME,
        "logs/meta_steps.csv holds 5 rows up to meta-step 5, not the checkpoint's 8 meta-steps",
        _truncate_log(5),
    ),
    "checkpoint log CSV padded": Case(RESUME, "holds 9 rows up to meta-step 9", lambda f, r: _pad_log(r)),
    "checkpoint state log truncated": Case(
        RESUME,
        "its log holds 3 rewards of 'meta' for 8 logged meta-steps",
        state(lambda s: s["log"]["rewards"].update(meta=s["log"]["rewards"]["meta"][:3])),
    ),
    "arrays.npz member claims 3.2 GB": Case(
        RESUME, "arrays.npz member huge.npy claims 3,200,000,000 bytes in", _npz_claiming((400_000_000,))
    ),
    "evaluate zip whose policy.pth claims 2 GB": Case(
        ["evaluate", "{dir}/agent.zip", "--env", "CartPole-v1"],
        "inflates to",
        _agent_claiming("policy.pth", 2_000_000_000),
    ),
    "evaluate zip whose data claims 3 GiB": Case(
        ["evaluate", "{dir}/agent.zip", "--env", "CartPole-v1"],
        "inflates to",
        _agent_claiming("data", 3 << 30),
    ),
    "evaluate zip whose data claims 100 MB": Case(
        ["evaluate", "{dir}/agent.zip", "--env", "CartPole-v1"],
        "its data is 100,000,000 bytes; at most 67,108,864",
        _agent_claiming("data", 100_000_000),
    ),
    "checkpoint model zip claims 2 GB": Case(
        RESUME,
        "models/meta.zip inflates to",
        lambda f, r: (
            (
                declare_size(r / "checkpoint" / "models" / "meta.zip", "policy.pth", 2_000_000_000),
                rehash(r / "checkpoint"),
            )
            and None
        ),
    ),
    "evaluate missing zip": Case(
        ["evaluate", "{dir}/nope.zip", "--env", "CartPole-v1"], "no prepared agent at", None
    ),
    "evaluate not a zip": Case(
        ["evaluate", "{dir}/agent.zip", "--env", "CartPole-v1"],
        "is not an SB3 model zip (not a zip file)",
        file("agent.zip", b"not a zip"),
    ),
    "evaluate zip without data": Case(
        ["evaluate", "{dir}/agent.zip", "--env", "CartPole-v1"],
        "is not an SB3 model zip (it has no data",
        zip_without_data,
    ),
    "evaluate wrong --algo": Case([*EVAL, "--algo", "ppo"], "holds a DQN agent, not ppo (--algo)", None),
    "evaluate unknown --algo": Case([*EVAL, "--algo", "ppo9"], "unknown algorithm 'ppo9' (--algo)", None),
    "evaluate on another env": Case(
        ["evaluate", "{zip}", "--env", "Acrobot-v1"],
        "expects an observation space of shape (4,); Acrobot-v1 has",
        None,
    ),
    # -- run directories -----------------------------------------------------------------
    "resume a run in use": Case(RESUME, "is in use by pid", hold_lock),
    "resume with another config": Case(
        RESUME, "was made with a different config: seed (0 -> 5)", config(lambda d: d.update(seed=5))
    ),
    "status of a missing run": Case(["status", "{dir}/nope"], "no run directory at", None),
    "status of a folder that is no run": Case(["status", "{dir}"], "is not a rein2 run directory", None),
    "graph -o unwritable": Case(
        ["graph", "{cfg}", "-o", "/sys/rein2.png"],
        "argument -o/--output: cannot write '/sys/rein2.png'",
        None,
    ),
    # -- checkpoints: valid manifest, bad content ----------------------------------------
    "checkpoint missing": Case(RESUME, "no checkpoint at", no_checkpoint),
    "manifest empty": Case(
        RESUME,
        "invalid manifest: it does not list state.json, arrays.npz",
        checkpoint_file("manifest.json", b"{}"),
    ),
    "manifest not json": Case(
        RESUME, "invalid manifest: Invalid JSON", checkpoint_file("manifest.json", b"{not json")
    ),
    "manifest a list": Case(
        RESUME,
        "invalid manifest: Input should be an object",
        checkpoint_file("manifest.json", b"[1, 2]"),
    ),
    "manifest escapes the folder": Case(
        RESUME,
        "lists the path '../result.json'",
        checkpoint_file(
            "manifest.json",
            json.dumps({"state.json": "0" * 64, "arrays.npz": "0" * 64, "../result.json": "0" * 64}).encode(),
        ),
    ),
    "file altered": Case(
        RESUME,
        "is corrupt: arrays.npz is missing or altered",
        checkpoint_file("arrays.npz", b"garbage", fix_hash=False),
    ),
    "unlisted file": Case(
        RESUME,
        "is corrupt: extra.bin is not in its manifest",
        lambda f, r: (r / "checkpoint" / "extra.bin").write_bytes(b"x") and None,
    ),
    "state lacks agents": Case(
        RESUME, "invalid state.json: agents: Field required", state(lambda s: s.pop("agents"))
    ),
    "state negative meta_steps": Case(
        RESUME,
        "invalid state.json: meta_steps: Input should be greater than or equal to 0",
        state(lambda s: s.update(meta_steps=-3)),
    ),
    "state not an object": Case(
        RESUME, "invalid state.json: Input should be an object", state(lambda s: [1, 2])
    ),
    "state bad rng": Case(
        RESUME,
        "invalid state.json: envs.meta.rng: Input should be a valid dictionary",
        state(lambda s: s["envs"]["meta"].update(rng=5)),
    ),
    "state fingerprint edited": Case(
        RESUME, "was made with a different config", state(lambda s: s.update(fingerprint="0" * 64))
    ),
    "model zip garbage": Case(
        RESUME,
        "is corrupt: models/meta.zip is not a zip file",
        checkpoint_file("models/meta.zip", b"garbage"),
    ),
    "arrays garbage": Case(RESUME, "cannot be read (arrays.npz", checkpoint_file("arrays.npz", b"garbage")),
    # -- a config path that is no config file ----------------------------------------------
    "config missing": Case(["validate", "{dir}/nope.yaml"], "cannot read config", None),
    "config is a folder": Case(["validate", "{dir}"], "cannot read config", None),
    "config is /dev/zero": Case(
        ["validate", "/dev/zero"], "cannot read config '/dev/zero': not a regular file"
    ),
    "config is a FIFO": Case(
        ["validate", "{dir}/fifo.yaml"],
        "fifo.yaml': not a regular file",
        lambda f, r: os.mkfifo(f / "fifo.yaml"),
    ),
    "config too large": Case(
        ["validate", "{cfg}"], "is larger than 1,000,000 bytes", text("# " + "x" * 1_000_001 + "\n")
    ),
}


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return finished_run(tmp_path_factory)


@pytest.mark.parametrize("name", list(CASES))
def test_bad_file_is_one_line_exit_2_and_changes_nothing(
    name: str, finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run_case(CASES[name], finished, tmp_path, capsys)


def test_good_yaml_still_loads(tmp_path: Path) -> None:
    """The guards refuse abuse only: merge keys may override, a few aliases are fine."""
    from rein2_tiers.config.load import load_yaml

    text = "base: &b {x: 1, y: 2}\nuse:\n  <<: *b\n  y: 3\nlist: [*b, *b]\n"
    assert load_yaml(text) == {
        "base": {"x": 1, "y": 2},
        "use": {"x": 1, "y": 3},
        "list": [{"x": 1, "y": 2}] * 2,
    }
    data = {**tiny_dict(), "name": "café"}
    (tmp_path / "c.yaml").write_bytes(("\ufeff" + yaml.safe_dump(data, allow_unicode=True)).encode())  # a BOM
    assert load_config(tmp_path / "c.yaml").name == "café"
