"""More of the bad-input table: control bytes, unbounded settings, hangs and tracebacks of a sweep.

Same harness as ``test_bad_input.py`` (``bad_input.run_case``): exit code 2, one stderr line
naming the culprit, and nothing under the case's folder changed.
"""

from __future__ import annotations

import errno
import io
import json
import os
import sys
import zipfile
from collections.abc import Callable
from pathlib import Path

import pytest
from bad_input import (
    EVAL,
    N0,
    N1,
    TRAIN,
    Case,
    bomb,
    config,
    finished_run,
    leaf_kwargs,
    meta_kwargs,
    run_case,
    text,
    write_config,
)

from rein2_tiers.cli import main as rein2

VALIDATE = ["validate", "{cfg}"]
PLOT = ["plot", "{run}", "-o", "{dir}/x.png"]
BINARY = bytes(range(256)) * 8


def _file(name: str, content: bytes) -> Callable[[Path, Path], None]:
    return lambda folder, run: (folder / name).write_bytes(content) and None


def _progress(content: bytes) -> Callable[[Path, Path], None]:
    return lambda folder, run: (run / "meta_steps" / "progress.csv").write_bytes(content) and None


def _deep_zip(folder: Path, run: Path) -> None:
    with zipfile.ZipFile(folder / "deep.zip", "w") as z:
        z.writestr("data", "[" * 200_000 + "]" * 200_000)
        z.writestr("policy.pth", b"x")


TRANSFER = "kind: transfer\nname: t\nresults: t\naxes: {seed: [1]}\noutputs: [x.json]\n"


def _study(extra: str) -> Callable[[Path, Path], None]:
    return _file("s.yaml", (TRANSFER + extra).encode())


def _fifo(folder: Path, run: Path) -> None:
    os.mkfifo(folder / "s.yaml")


STUDY = ["study", "status", "{dir}/s.yaml"]


def _edited_config_and_stale_lock(folder: Path, run: Path) -> None:
    """A run killed mid-way (its lock file left behind) whose config.json was then edited."""
    saved = json.loads((run / "config.json").read_text())
    saved["evaluation"]["episodes"] += 1
    (run / "config.json").write_text(json.dumps(saved))
    (run / ".lock").write_text("999999\n")


CASES: dict[str, Case] = {
    # -- control characters in a config: a YAML reader error, once outside the loader's try ----
    "ESC byte": Case(
        VALIDATE, "line 2: control character 0x1b is not allowed", text(b"seed: 0\nname: a\x1bb\n")
    ),
    "DEL byte": Case(VALIDATE, "line 1: control character 0x7f is not allowed", text(b"name: a\x7f\n")),
    "NUL byte": Case(TRAIN, "line 1: control character 0x00 is not allowed", text(b"seed: 0\x00\n")),
    # -- every numeric learner setting has an upper bound --------------------------------------
    "learning_rate 1e30": Case(
        TRAIN, f"{N0}.kwargs.learning_rate: must be <= 10, got 1e+30", config(meta_kwargs(learning_rate=1e30))
    ),
    "learning_rate_times_k 1e30": Case(
        TRAIN,
        f"{N0}.learning_rate_times_k: gives learning_rate 1.66667e+29 for 6 action dimensions; at most 10",
        config(lambda d: d["hierarchy"]["nodes"][0]["learner"].update(learning_rate_times_k=1e30)),
    ),
    "n_epochs 10**6": Case(
        TRAIN, f"{N0}.kwargs.n_epochs: must be an integer <= 1,000", config(meta_kwargs(n_epochs=10**6))
    ),
    "n_steps 10**9": Case(
        TRAIN, f"{N0}.kwargs.n_steps: must be an integer <= 1,000,000", config(meta_kwargs(n_steps=10**9))
    ),
    "batch_size 10**9": Case(
        VALIDATE,
        f"{N0}.kwargs.batch_size: must be an integer <= 1,000,000",
        config(meta_kwargs(batch_size=10**9)),
    ),
    "buffer_size 10**9": Case(
        TRAIN,
        f"{N1}.kwargs.buffer_size: must be an integer <= 10,000,000",
        config(leaf_kwargs(buffer_size=10**9)),
    ),
    "gradient_steps 10**6": Case(
        VALIDATE,
        f"{N1}.kwargs.gradient_steps: must be an integer <= 1,000 (or -1)",
        config(leaf_kwargs(gradient_steps=10**6)),
    ),
    "train_freq 10**9": Case(
        VALIDATE,
        f"{N1}.kwargs.train_freq: must be an integer <= 1,000,000",
        config(leaf_kwargs(train_freq=10**9)),
    ),
    "train --meta-steps 10**10": Case(
        [*TRAIN, "--meta-steps", str(10**10)], "train.meta_steps: Input should be less than or equal to", None
    ),
    "outer horizon 10**20": Case(
        VALIDATE,
        "hierarchy.nodes[0].outer.horizon: Input should be less than or equal to 1000000",
        config(lambda d: d["hierarchy"]["nodes"][0]["outer"].update(horizon=10**20)),
    ),
    "checkpoint_every 10**12": Case(
        TRAIN,
        "train.checkpoint_every: Input should be less than or equal to",
        config(lambda d: d["train"].update(checkpoint_every=10**12)),
    ),
    # -- files that are not what they claim: one line, not UnicodeDecodeError / csv / RecursionError --
    "plot a binary CSV": Case(
        ["plot", "{dir}/b.csv", "-o", "{dir}/x.png"], "b.csv: not a CSV: not UTF-8", _file("b.csv", BINARY)
    ),
    "plot a binary progress.csv": Case(PLOT, "progress.csv: not a CSV: not UTF-8", _progress(BINARY)),
    "plot a binary --baseline": Case(
        [*PLOT, "--baseline", "{dir}/b.csv"], "b.csv: not a CSV: not UTF-8", _file("b.csv", BINARY)
    ),
    "plot a 300 kB CSV field": Case(
        PLOT,
        "progress.csv: not a CSV: field larger than field limit",
        _progress(b"meta_step,inner_steps,score\n1,2," + b"9" * 300_000 + b"\n"),
    ),
    "plot --baseline not numbers": Case(
        [*PLOT, "--baseline", "{dir}/b.csv"],
        "b.csv: line 2: env_steps and score must be numbers",
        _file("b.csv", b"env_steps,score\n1,x\n"),
    ),
    "evaluate a 200 000-deep data JSON": Case(
        ["evaluate", "{dir}/deep.zip", "--env", "CartPole-v1"], "its data is nested too deeply", _deep_zip
    ),
    # -- arguments without a bound, or empty ---------------------------------------------------
    "evaluate --episodes 10**8": Case(
        [*EVAL[:-1], "100000000"], "argument --episodes: expected an integer in [1, 100000]", None
    ),
    "evaluate --episodes 2**68": Case(
        [*EVAL[:-1], str(25 * 2**64)], "argument --episodes: expected an integer in [1, 100000]", None
    ),
    "train --out ''": Case(
        ["train", "{cfg}", "--out", ""], "argument --out: expected a folder, got an empty", None
    ),
    "train --resume ''": Case(["train", "--resume", ""], "argument --resume: expected a folder", None),
    "study run --workers -4": Case(
        ["study", "run", "{dir}/s.yaml", "--workers", "-4"],
        "argument --workers: expected an integer in [0, 256]",
        _study("run: transfer-paired\n"),
    ),
    "run name with a newline": Case(
        TRAIN, "holds U+000A: a run name is printable", config(lambda d: d.update(name="a\nb"))
    ),
    "run name with U+202E": Case(
        TRAIN, "holds U+202E: a run name is printable", config(lambda d: d.update(name="a\u202eb"))
    ),
    "resume of an edited config.json": Case(
        ["train", "--resume", "{run}"],
        "was made with a different config: evaluation.episodes (3 -> 4)",
        _edited_config_and_stale_lock,
    ),
    "resume of a 200 000-deep config.json": Case(
        ["train", "--resume", "{run}"],
        "the run's saved config cannot be read (saved config",
        lambda folder, run: (run / "config.json").write_text("[" * 200_000 + "]" * 200_000) and None,
    ),
    # -- study files: read bounded, and their scripts only from the package's benchmarks/ ------
    "study status /dev/zero": Case(
        ["study", "status", "/dev/zero"], "cannot read study '/dev/zero': not a regular file"
    ),
    "study status a FIFO": Case(STUDY, "s.yaml': not a regular file", _fifo),
    "study alias bomb under expect": Case(
        ["study", "report", "{dir}/s.yaml"],
        "YAML nodes (aliases expanded)",
        _study(
            "run: transfer-paired\nexpect:\n" + "".join("  " + line + "\n" for line in bomb().splitlines())
        ),
    ),
    "study status of a 10**6-trial transfer grid": Case(
        STUDY,
        "s.yaml: axes: 1,000,000 trials; a study file holds at most 10,000",
        _file(
            "s.yaml",
            b"kind: transfer\nname: t\nresults: t\noutputs: [x.json]\n"
            + b"run: transfer-paired\n"
            + b"axes: {a: %s, b: %s, c: %s}\n" % ((str(list(range(100))).encode(),) * 3),
        ),
    ),
    "study status of a 10**6-trial grid": Case(
        STUDY,
        "s.yaml: trials: 1,000,000 trials; a study file holds at most 10,000",
        _file(
            "s.yaml",
            b"name: g\ntrials:\n  - config: c.yaml\n    seeds: %s\n    variants: {%s}\n"
            % (str(list(range(1000))).encode(), ", ".join(f"v{i}: {{}}" for i in range(1000)).encode()),
        ),
    ),
    "study command: a script path is no key": Case(
        ["study", "run", "{dir}/s.yaml"],
        "command: unknown key",
        _study("command: [/bin/sh.py]\n"),
    ),
    "study run: a path is no study function": Case(
        STUDY,
        "run: '/bin/sh' is no study function; known: ",
        _study("run: /bin/sh\n"),
    ),
    "study run: a .. escape is no study function": Case(
        STUDY,
        "run: 'benchmarks/../../x.py' is no study function; known: ",
        _study("run: benchmarks/../../x.py\n"),
    ),
    "study report.run: a path is no study function": Case(
        ["study", "report", "{dir}/s.yaml"],
        "report.run: '/tmp/x.py' is no study function; known: ",
        _study("run: transfer-paired\nreport: {run: /tmp/x.py}\n"),
    ),
}


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return finished_run(tmp_path_factory)


@pytest.mark.parametrize("name", list(CASES))
def test_sweep_input_is_one_line_exit_2_and_changes_nothing(
    name: str, finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run_case(CASES[name], finished, tmp_path, capsys)


def test_a_transfer_study_takes_a_relative_results_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--results rel`` is below the cwd (it was a ValueError from ``Path.relative_to``)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text(TRANSFER + "run: transfer-paired\n")
    assert rein2(["study", "status", "s.yaml", "--results", "rel"]) == 0
    assert capsys.readouterr().out.startswith("s1\tnew")


class _FullDevice(io.StringIO):
    """stdout on a full device: every write fails with ENOSPC."""

    def write(self, text: str) -> int:
        raise OSError(errno.ENOSPC, "No space left on device")


def test_a_full_stdout_stops_the_printing_not_the_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``rein2 train ... > /dev/full``: the run finishes (it was "the disk is full" and an unfinished run)."""
    cfg = write_config(tmp_path)
    monkeypatch.setattr(sys, "stdout", _FullDevice())
    assert rein2(["train", str(cfg), "--out", str(tmp_path / "out"), "-v"]) == 0
    assert capsys.readouterr().err == ""
    (run,) = (tmp_path / "out").iterdir()
    assert (run / "result.json").is_file()
