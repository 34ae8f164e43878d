"""Run, status and report of a transfer study (:mod:`rein2_tiers.study.transfer`): functions, one at a time.

A trial is one call of the study's registered function, in this process, under the trial's lock,
one after another (the experiments are single-threaded). A finished trial is skipped; a
``changed`` one (its outputs were made with another setting) is left alone and named, never
overwritten. The report (``<results>/study.md``) lists every trial with its status and the
``fields`` of its first output; ``report`` (the experiment's own tables) is called after.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from rein2_tiers.errors import ConfigError, Rein2Error, one_line
from rein2_tiers.study.format import read_json
from rein2_tiers.study.outputs import OUTPUTS, restore_missing
from rein2_tiers.study.transfer import (
    FunctionTrial,
    TransferStudy,
    build_function_trials,
    checked_args,
    dotted,
    function_trial_status,
    load_transfer_study,
    study_function,
)
from rein2_tiers.study.trials import TrialBusy, default_results, matches, project_root, trial_lock


@dataclass(frozen=True)
class OpenTransfer:
    """A validated transfer study, its trials, its results folder and its checkout."""

    study: TransferStudy
    trials: list[FunctionTrial]
    out: Path
    root: Path


def committed_record(path: str | Path, study: TransferStudy) -> Path:
    """The committed record of a transfer study's outputs: ``../results/<first part of results>``
    beside the study file (``benchmarks/results/transfer_heldout`` for ``benchmarks/studies/*``)."""
    return Path(path).resolve().parent.parent / "results" / Path(study.results).parts[0]


def open_transfer(path: str | Path, results: str | Path | None = None) -> OpenTransfer:
    """Load a transfer study; ``results`` is the parent of its folder (default: ./rein2_results).

    The committed outputs (its record's ``outputs.jsonl``) that the results folder lacks are
    written there first, so committed trials read finished wherever the study runs."""
    study = load_transfer_study(path)
    root = project_root(path)
    parent = (Path(results) if results is not None else default_results(path)).resolve()
    record = committed_record(path, study)
    if (record / OUTPUTS).is_file():
        try:
            restore_missing(record, parent / Path(study.results).parts[0])
        except (OSError, ValueError) as err:
            raise ConfigError("results", f"cannot restore the committed outputs of {record}: {err}") from None
    out = parent / study.results
    return OpenTransfer(study, build_function_trials(study, out, root), out, root)


def transfer_status(path: str | Path, results: str | Path | None = None) -> list[tuple[str, str, str]]:
    """(trial id, status, the function's arguments) per trial."""
    s = open_transfer(path, results)
    return [(t.id, function_trial_status(s.study, t, s.out), t.shown()) for t in s.trials]


def _run_one(s: OpenTransfer, trial: FunctionTrial, log: Callable[[str], None]) -> str:
    fn, _ = study_function(s.study.run)
    try:
        with trial_lock(s.out / "runs" / trial.id):
            log(f"{trial.id}: {s.study.run} {trial.shown()}")
            fn(trial.args)
    except TrialBusy:
        return "busy"
    except Rein2Error as err:
        return f"failed ({one_line(str(err))})"
    return "ok" if function_trial_status(s.study, trial, s.out) == "finished" else "failed (outputs missing)"


def run_transfer(
    path: str | Path,
    *,
    only: Sequence[str] | None = None,
    results: str | Path | None = None,
    log: Callable[[str], None] = print,
) -> tuple[Path, dict[str, str]]:
    """Run the unfinished trials (finished skipped, changed left alone), then report; (folder, outcomes)."""
    s = open_transfer(path, results)
    chosen = [t for t in s.trials if matches(t.id, only)]
    if only and not chosen:
        raise ConfigError("--only", f"no trial matches {list(only)}")
    states = {t.id: function_trial_status(s.study, t, s.out) for t in chosen}
    outcome = {tid: "skipped" for tid, state in states.items() if state == "finished"}
    todo = [t for t in chosen if states[t.id] not in ("finished", "changed")]
    for tid in (tid for tid, state in states.items() if state == "changed"):
        outcome[tid] = "changed"
        log(f"{tid}: its outputs were made with another setting ({s.study.expect}); move them to rerun")
    log(
        f"study {s.study.name}: {len(s.trials)} trials, {len(outcome)} not run, {len(todo)} to run in {s.out}"
    )
    for trial in todo:
        outcome[trial.id] = _run_one(s, trial, log)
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
    """Write ``<results>/study.md`` (then call the study's ``report`` function); the paths written."""
    s = open_transfer(path, results)
    axes = list(s.study.axes)
    lines = [f"# {s.study.name}", "", s.study.description.strip(), ""] if s.study.description else []
    lines = lines or [f"# {s.study.name}", ""]
    lines += [
        f"Written by `rein2 study report`: one trial = one call of `{s.study.run}`; a trial is",
        "finished when all its outputs exist" + (f" and hold {s.study.expect}." if s.study.expect else "."),
        "",
        "| trial | " + " | ".join([*axes, "status", *s.study.fields]) + " |",
        "|" + "---|" * (len(axes) + 2 + len(s.study.fields)),
    ]
    counts: dict[str, int] = {}
    for t in s.trials:
        state = function_trial_status(s.study, t, s.out)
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
    if s.study.report is not None:
        report_args = checked_args(s.study.report, {"results": str(s.out)}, s.root, "report.args")
        study_function(s.study.report.run)[0](report_args)
    return written
