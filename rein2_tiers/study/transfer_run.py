"""Run, status and report of a transfer study (:mod:`rein2_tiers.study.transfer`): scripts, one at a time.

A trial is one call of the study's script (``python SCRIPT ARGS`` in the checkout, the same
interpreter; with ``--workers 0`` in this process), under the trial's lock, one after another: the
scripts are single-threaded and the machines they were measured on have few cores. A finished
trial is skipped; a ``changed`` one (its outputs were made with another setting) is left alone and
named, never overwritten. The report (``<results>/study.md``) lists every trial with its status
and the ``fields`` of its first output; ``report_command`` (the experiment's own tables) runs after.
"""

from __future__ import annotations

import os
import runpy
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from rein2_tiers.errors import ConfigError
from rein2_tiers.study.format import read_json
from rein2_tiers.study.transfer import (
    ScriptTrial,
    TransferStudy,
    _fill,
    build_script_trials,
    checked_script,
    dotted,
    load_transfer_study,
    script_trial_status,
)
from rein2_tiers.study.trials import TrialBusy, default_results, matches, project_root, trial_lock


@dataclass(frozen=True)
class OpenTransfer:
    """A validated transfer study, its trials, its results folder and its checkout."""

    study: TransferStudy
    trials: list[ScriptTrial]
    out: Path
    root: Path
    shown: str  # the results folder as the scripts are given it ({results})


def open_transfer(path: str | Path, results: str | Path | None = None) -> OpenTransfer:
    """Load a transfer study; ``results`` is the parent of its folder (default: the checkout's)."""
    study = load_transfer_study(path)
    checked_script(study.command[0], "command")
    if study.report_command:
        checked_script(study.report_command[0], "report_command")
    root = project_root(path)
    out = ((Path(results) if results is not None else default_results(path)) / study.results).resolve()
    shown = str(out.relative_to(root)) if out.is_relative_to(root) else str(out)
    return OpenTransfer(study, build_script_trials(study, out, shown), out, root, shown)


def transfer_status(path: str | Path, results: str | Path | None = None) -> list[tuple[str, str, str]]:
    """(trial id, status, the script's arguments) per trial."""
    s = open_transfer(path, results)
    return [(t.id, script_trial_status(s.study, t, s.out), " ".join(t.argv[1:])) for t in s.trials]


def _in_process(script: Path, args: Sequence[str], root: Path) -> int:
    """The script as ``__main__`` in this process (sys.argv, sys.path[0] and the cwd as its own run)."""
    saved_argv, saved_path, saved_cwd = sys.argv[:], sys.path[:], os.getcwd()
    sys.argv = [str(script), *args]
    sys.path.insert(0, str(script.parent))
    os.chdir(root)
    try:
        runpy.run_path(str(script), run_name="__main__")
        return 0
    except SystemExit as end:
        return end.code if isinstance(end.code, int) else (0 if end.code is None else 1)
    finally:
        sys.argv, sys.path[:] = saved_argv, saved_path
        os.chdir(saved_cwd)


def _run_one(s: OpenTransfer, trial: ScriptTrial, log: Callable[[str], None], in_process: bool) -> str:
    script = checked_script(trial.argv[0], "command")
    try:
        with trial_lock(s.out / "runs" / trial.id):
            log(f"{trial.id}: {' '.join(trial.argv)}")
            if in_process:
                code = _in_process(script, trial.argv[1:], s.root)
            else:
                argv = [sys.executable, str(script), *trial.argv[1:]]
                code = subprocess.run(argv, cwd=s.root, check=False).returncode
    except TrialBusy:
        return "busy"
    if code != 0:
        return f"failed (exit {code})"
    return "ok" if script_trial_status(s.study, trial, s.out) == "finished" else "failed (outputs missing)"


def run_transfer(
    path: str | Path,
    *,
    only: Sequence[str] | None = None,
    results: str | Path | None = None,
    in_process: bool = False,
    log: Callable[[str], None] = print,
) -> tuple[Path, dict[str, str]]:
    """Run the unfinished trials (finished skipped, changed left alone), then report; (folder, outcomes).

    ``in_process`` (``rein2 study run --workers 0``) runs each script in this process instead of its
    own: no interpreter start and imports per trial (tests, debugging).
    """
    s = open_transfer(path, results)
    chosen = [t for t in s.trials if matches(t.id, only)]
    if only and not chosen:
        raise ConfigError("--only", f"no trial matches {list(only)}")
    states = {t.id: script_trial_status(s.study, t, s.out) for t in chosen}
    outcome = {tid: "skipped" for tid, state in states.items() if state == "finished"}
    todo = [t for t in chosen if states[t.id] not in ("finished", "changed")]
    for tid in (tid for tid, state in states.items() if state == "changed"):
        outcome[tid] = "changed"
        log(f"{tid}: its outputs were made with another setting ({s.study.expect}); move them to rerun")
    log(
        f"study {s.study.name}: {len(s.trials)} trials, {len(outcome)} not run, {len(todo)} to run in {s.out}"
    )
    for trial in todo:
        outcome[trial.id] = _run_one(s, trial, log, in_process)
    for written in report_transfer(path, results):
        log(f"wrote {written}")
    return s.out, outcome


def _cell(value: object) -> str:
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:,.1f}"
    return f"{value:,}" if isinstance(value, int) and not isinstance(value, bool) else str(value)


def report_transfer(path: str | Path, results: str | Path | None = None) -> list[Path]:
    """Write ``<results>/study.md`` (and run ``report_command``); the paths written."""
    s = open_transfer(path, results)
    axes = list(s.study.axes)
    lines = [f"# {s.study.name}", "", s.study.description.strip(), ""] if s.study.description else []
    lines = lines or [f"# {s.study.name}", ""]
    lines += [
        f"Written by `rein2 study report`: one trial = one call of `{s.study.command[0]}`; a trial is",
        "finished when all its outputs exist" + (f" and hold {s.study.expect}." if s.study.expect else "."),
        "",
        "| trial | " + " | ".join([*axes, "status", *s.study.fields]) + " |",
        "|" + "---|" * (len(axes) + 2 + len(s.study.fields)),
    ]
    counts: dict[str, int] = {}
    for t in s.trials:
        state = script_trial_status(s.study, t, s.out)
        counts[state] = counts.get(state, 0) + 1
        first = read_json(t.outputs[0]) if t.outputs[0].is_file() else {}
        cells = [t.id, *(str(t.values[a]) for a in axes), state]
        cells += [_cell(dotted(first, key)) for key in s.study.fields.values()]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", ", ".join(f"{n} {state}" for state, n in sorted(counts.items())) + f" of {len(s.trials)}."]
    s.out.mkdir(parents=True, exist_ok=True)
    report = s.out / "study.md"
    report.write_text("\n".join(lines) + "\n")
    written = [report]
    if s.study.report_command:
        cmd = [_fill(item, {"results": s.shown}, "report_command") for item in s.study.report_command]
        script = checked_script(cmd[0], "report_command")
        done = subprocess.run([sys.executable, str(script), *cmd[1:]], cwd=s.root, check=False)
        if done.returncode != 0:
            raise ConfigError("report_command", f"{' '.join(cmd)} exited with {done.returncode}")
    return written
