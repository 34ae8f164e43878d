"""Sizes are checked before allocation and files are read with limits: proven under an address-space limit.

One subprocess runs every case through the CLI in-process with ``RLIMIT_AS`` at
:data:`ADDRESS_SPACE` (set in ``preexec_fn``), so a regression that allocates what a hostile
input asks for fails with a MemoryError traceback (or the timeout) instead of eating the
machine's RAM. Each case must end with exit code 2 and one stderr line naming the problem.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from bad_input import finished_run, rehash
from conftest import ROOT, tiny_dict

ADDRESS_SPACE = 3 << 29
"""1.5 GiB: torch, SB3 and a tiny run fit; none of the sizes below would."""

RUNNER = """
import contextlib, io, json, sys
from rein2_tiers import cli
out = {}
for name, argv in json.loads(sys.argv[1]).items():
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = cli.main(argv)
        except MemoryError:
            code = "MemoryError"
    out[name] = [code, err.getvalue()]
print(json.dumps(out))
"""


def _bomb(path: Path, inflated: int) -> None:
    """A real zip bomb: the run's prepared agent with a ``policy.pth`` of ``inflated`` zero bytes."""
    import zipfile

    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as archive:
        archive.writestr(
            "data", json.dumps({"policy_class": {"__module__": "stable_baselines3.dqn.policies"}})
        )
        with archive.open("policy.pth", "w", force_zip64=True) as member:
            chunk = bytes(16 << 20)
            for _ in range(inflated // len(chunk)):
                member.write(chunk)


def _config(folder: Path, name: str, **changes: object) -> str:
    data = tiny_dict()
    for section, values in changes.items():
        data[section] = {**data.get(section, {}), **values}  # type: ignore[dict-item]
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return finished_run(tmp_path_factory)


def test_hostile_sizes_are_refused_under_an_address_space_limit(finished: Path, tmp_path: Path) -> None:
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    (run / "result.json").unlink()
    ckpt = run / "checkpoint"
    import io
    import zipfile

    import numpy as np

    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "<f8", "fortran_order": False, "shape": (400_000_000,)}
    )
    with zipfile.ZipFile(ckpt / "arrays.npz", "a") as archive:
        archive.writestr("huge.npy", header.getvalue())
    rehash(ckpt)
    _bomb(tmp_path / "bomb.zip", 1_200 << 20)
    with open(tmp_path / "sparse.yaml", "wb") as f:
        f.truncate(3 << 30)  # 3 GiB of zeros that take no disk
    good = _config(tmp_path, "good", train={"meta_steps": 8, "checkpoint_every": 4})
    cases = {
        "validate /dev/zero": (["validate", "/dev/zero"], "not a regular file"),
        "validate a 3 GiB config": (
            ["validate", str(tmp_path / "sparse.yaml")],
            "larger than 1,000,000 bytes",
        ),
        "evaluate a 1.2 GB zip bomb": (
            ["evaluate", str(tmp_path / "bomb.zip"), "--env", "CartPole-v1"],
            "inflates to 1,258,",
        ),
        "train episodes 10**12": (
            ["train", _config(tmp_path, "e", evaluation={"episodes": 10**12}), "--out", str(tmp_path / "o")],
            "evaluation.episodes: Input should be less than or equal to 100000",
        ),
        "train final_episodes 10**12": (
            [
                "train",
                _config(tmp_path, "f", evaluation={"final_episodes": 10**12}),
                "--out",
                str(tmp_path / "o"),
            ],
            "evaluation.final_episodes",
        ),
        "train n_envs 10**6": (
            ["train", _config(tmp_path, "n", train={"n_envs": 10**6}), "--out", str(tmp_path / "o")],
            "train.n_envs",
        ),
        "resume a checkpoint with a 3.2 GB array": (
            ["train", good, "--resume", str(run)],
            "arrays.npz member huge.npy claims 3,200,000,000 bytes",
        ),
    }

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))

    proc = subprocess.run(
        [sys.executable, "-c", RUNNER, json.dumps({k: v[0] for k, v in cases.items()})],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        preexec_fn=limit,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    results = json.loads(proc.stdout.strip().splitlines()[-1])
    for name, (_, expect) in cases.items():
        code, err = results[name]
        assert code == 2, (name, err)
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, (name, err)
        assert expect in err, (name, err)
    assert not (tmp_path / "o").exists() or list((tmp_path / "o").iterdir()) == []
