"""The study as one call: open it, run it (skipping finished trials), report it, say its status."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from rein2_tiers.errors import ConfigError
from rein2_tiers.study.record import TABLE, record
from rein2_tiers.study.schema import StudyFile, load_study
from rein2_tiers.study.transfer import is_transfer
from rein2_tiers.study.trials import Trial, build_trials, default_results, matches, project_root, trial_status


@dataclass(frozen=True)
class OpenStudy:
    """A validated study file, its trials and its results folder."""

    path: Path
    study: StudyFile
    trials: list[Trial]
    out: Path  # <results>/<study name>/

    @property
    def root(self) -> Path:
        return project_root(self.path)


def study_folder(path: str | Path, study: StudyFile, results: str | Path | None) -> Path:
    """``<results>/<name>``; without ``results``, the study's ``record`` (relative to the study file)
    when it names one, else ``./rein2_results/<name>``."""
    if results is not None:
        return Path(results) / study.name
    if study.record is not None:
        return Path(os.path.normpath(Path(path).parent / study.record))
    return default_results(path) / study.name


def open_study(path: str | Path, results: str | Path | None = None) -> OpenStudy:
    """Load and expand a study file; its folder is :func:`study_folder`."""
    if is_transfer(path):
        raise ConfigError(str(path), "a transfer study has run, status and report only (kind: transfer)")
    study = load_study(path)
    trials = build_trials(study, path)
    return OpenStudy(Path(path), study, trials, study_folder(path, study, results))


def study_status(path: str | Path, results: str | Path | None = None) -> list[tuple[str, str, str]]:
    """(trial id, status, config hash) per trial (a transfer study: its function's arguments instead)."""
    if is_transfer(path):
        from rein2_tiers.study.transfer_run import transfer_status

        return transfer_status(path, results)
    s = open_study(path, results)
    return [(t.id, trial_status(t, s.out), t.config_hash) for t in s.trials]


def report_study(path: str | Path, results: str | Path | None = None, plots: bool = False) -> list[Path]:
    """Rewrite ``report.md`` (and ``factory_report.md``, PNGs) from the trial files or, where they
    are absent, ``trials.csv``; the paths written."""
    from rein2_tiers.study.factory import write_factory_report
    from rein2_tiers.study.report import write_plots, write_report

    if is_transfer(path):
        from rein2_tiers.study.transfer_run import report_transfer

        return report_transfer(path, results)
    s = open_study(path, results)
    write_report(s.study, s.trials, s.out)
    written = [s.out / "report.md"]
    if s.study.factory_report:
        write_factory_report(s.study, s.trials, s.out)
        written.append(s.out / "factory_report.md")
    if plots:
        written += write_plots(s.study, s.trials, s.out)
    return written


def compact_study(path: str | Path, results: str | Path | None = None) -> Path:
    """Fold a study folder's trial JSONs into ``trials.csv`` (kept rows stay); the table's path."""
    s = open_study(path, results)
    table = record(s.out, [t.id for t in s.trials]) if s.out.is_dir() else None
    if table is None:
        raise ConfigError(str(path), f"no trial files and no {TABLE} in {s.out}: nothing to record")
    return table


def run_study(
    study_path: str | Path,
    *,
    workers: int = 2,
    ray: bool = False,
    address: str | None = None,
    only: Sequence[str] | None = None,
    results: str | Path | None = None,
    report_only: bool = False,
    plots: bool = False,
    log: Callable[[str], None] = print,
) -> tuple[Path, dict[str, str]]:
    """Run a study file (skipping finished trials) and write its report; (results folder, outcomes)."""
    from rein2_tiers.study.factory import keep_top_models
    from rein2_tiers.study.runner import run_trials

    if is_transfer(study_path):  # functions, one trial at a time (rein2_tiers.study.transfer_run)
        from rein2_tiers.study.transfer_run import run_transfer

        if ray or address:
            raise ConfigError("--ray", "a transfer study runs its functions here, one at a time (no Ray)")

        return run_transfer(study_path, only=only, results=results, log=log)
    s = open_study(study_path, results)
    outcome: dict[str, str] = {}
    if not report_only:
        chosen = [t for t in s.trials if matches(t.id, only)]
        if only and not chosen:
            raise ConfigError("--only", f"no trial matches {list(only)}")
        todo = []
        for t in chosen:
            if trial_status(t, s.out) == "finished":
                outcome[t.id] = "skipped"
            else:
                todo.append(t)
        if todo:
            log(
                f"study {s.study.name}: {len(s.trials)} trials, {len(outcome)} finished (skipped), "
                f"{len(todo)} to run in {s.out}"
            )
        else:
            log(
                f"study {s.study.name}: {len(outcome)} trials already recorded in {s.out / TABLE}; "
                "nothing to run (use --results DIR to rerun them there)"
            )
        if todo:
            outcome.update(run_trials(todo, s.out, workers, ray, address, log, root=s.root))
            record(s.out, [t.id for t in s.trials])
        if s.study.factory_report:
            for path in keep_top_models(s.trials, s.out):
                log(f"kept {path}")
    for path in report_study(study_path, results, plots):
        log(path.read_text() if path.suffix == ".md" else f"wrote {path}")
    return s.out, outcome
