"""``rein2 study run | status | report | plot | rehash | compact | tune``: the ``rein2 study`` group.

Parsing and printing only; the work is in :mod:`rein2_tiers.study.api`. Registered from
``rein2_tiers.cli`` by ``add_parser`` / ``main``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

HELP = "run a study (configs x variants x seeds), or show, report or plot its trials"


MAX_WORKERS = 256
"""Most trial processes at once (a worker is a whole training process)."""


def _workers(text: str) -> int:
    """``--workers``: 0 (in this process) to :data:`MAX_WORKERS`; argparse turns the error into one line."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 0 <= value <= MAX_WORKERS:
        raise argparse.ArgumentTypeError(f"expected an integer in [0, {MAX_WORKERS}], got {text}")
    return value


def _study_args(p: argparse.ArgumentParser, many: bool = False) -> None:
    if many:
        p.add_argument("studies", nargs="+", metavar="study", help="study YAML file(s)")
    else:
        p.add_argument("study", help="study YAML file")
    p.add_argument(
        "--results",
        default=None,
        help="parent of the study's results folder (default: the study file's record folder if it "
        "names one, else ./rein2_results)",
    )


def add_parser(sub: Any) -> None:
    """Add ``study`` and its subcommands to the ``rein2`` subparsers."""
    p = sub.add_parser("study", help=HELP, description=HELP)
    cmds = p.add_subparsers(
        dest="study_command", required=True, metavar="{run,status,report,plot,rehash,compact,tune}"
    )
    run = cmds.add_parser("run", help="train the study's unfinished trials (resuming them), then report")
    _study_args(run)
    run.add_argument("--workers", type=_workers, default=2, help="trials at once (0: in this process)")
    run.add_argument("--ray", action="store_true", help="run trials as Ray tasks on a local Ray")
    run.add_argument(
        "--address", default=None, help="run trials as Ray tasks on this Ray cluster (auto, HOST:PORT)"
    )
    run.add_argument("--only", action="append", help="trial-id glob (or substring); repeatable")
    run.add_argument(
        "--plot",
        action="store_true",
        help="also draw <study>/<label>.png per trials entry and <study>/cells.png",
    )
    status = cmds.add_parser("status", help="list the trials: finished, running, partial, failed, new")
    _study_args(status)
    report = cmds.add_parser(
        "report", help="rebuild report.md (and factory_report.md) from the trial files or trials.csv"
    )
    _study_args(report, many=True)
    report.add_argument("--plot", action="store_true", help="also draw the PNGs")
    plot = cmds.add_parser(
        "plot", help="draw <study>/<label>.png per trials entry and <study>/cells.png (the Table 1 cells)"
    )
    _study_args(plot)
    rehash = cmds.add_parser(
        "rehash",
        help="after a change that keeps behaviour: accept finished trials under the current config hash",
    )
    _study_args(rehash)
    compact = cmds.add_parser(
        "compact",
        help="fold the study folder's trial JSONs (and their curves' numbers) into trials.csv",
        description="Write <study>/trials.csv, one row per trial, from its <trial>.json/.csv files and "
        "the rows already there: all that report and run need once the trial files are gone.",
    )
    _study_args(compact)
    tune = cmds.add_parser(
        "tune",
        help="Optuna search over a study's overrides (its search: section); rerun to continue",
        description="Sample the search: section's space (TPE, seeded), train each point on the tuning "
        "seeds, prune the weak ones (median), write points/*.json and report.md. Resumable.",
    )
    _study_args(tune)
    tune.add_argument("--workers", type=_workers, default=2, help="points at once (0: in this process)")
    tune.add_argument("--trials", type=int, default=None, help="total points (default: search.n_trials)")
    tune.add_argument("--ray", action="store_true", help="run points as Ray tasks on a local Ray")
    tune.add_argument(
        "--address", default=None, help="run points as Ray tasks on this Ray cluster (auto, HOST:PORT)"
    )
    tune.add_argument("--report", action="store_true", help="only rewrite and print report.md")


def main(args: argparse.Namespace) -> int:
    """Run one ``rein2 study`` subcommand; Rein2Error propagates to ``rein2``'s one-line handler."""
    from rein2_tiers.study import api

    cmd = args.study_command
    if cmd == "status":
        for trial_id, state, digest in api.study_status(args.study, args.results):
            print(f"{trial_id}\t{state}\t{digest}")
        return 0
    if cmd == "report":
        for study in args.studies:
            for path in api.report_study(study, args.results, plots=args.plot):
                print(
                    path.read_text() if len(args.studies) == 1 and path.suffix == ".md" else f"wrote {path}"
                )
        return 0
    if cmd == "plot":
        from rein2_tiers.study.report import write_plots

        s = api.open_study(args.study, args.results)
        for path in write_plots(s.study, s.trials, s.out):
            print(f"wrote {path}")
        return 0
    if cmd == "tune":
        return _tune(args)
    if cmd == "compact":
        print(f"wrote {api.compact_study(args.study, args.results)}")
        return 0
    if cmd == "rehash":
        from rein2_tiers.study.report import rehash

        s = api.open_study(args.study, args.results)
        for line in rehash(s.trials, s.out):
            print(line)
        return 0
    try:
        _, outcome = api.run_study(
            args.study,
            workers=args.workers,
            ray=args.ray,
            address=args.address,
            only=args.only,
            results=args.results,
            plots=args.plot,
        )
    except KeyboardInterrupt:
        print("interrupted: rerun the same command to resume", file=sys.stderr)
        return 130
    failed = [k for k, v in outcome.items() if v not in ("ok", "skipped")]
    if failed:
        print(f"{len(failed)} trial(s) not finished: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


def _tune(args: argparse.Namespace) -> int:
    from rein2_tiers.study import tune

    if args.report:
        search, out, _ = tune.open_search(args.study, args.results)
        print(tune.write_tune_report(search, out).read_text())
        return 0
    try:
        out, _ = tune.tune(
            args.study,
            workers=args.workers,
            ray=args.ray,
            address=args.address,
            results=args.results,
            n_trials=args.trials,
        )
    except KeyboardInterrupt:
        print("interrupted: rerun the same command to continue the search", file=sys.stderr)
        return 130
    print((out / "report.md").read_text())
    return 0
