"""The ``rein2`` command: validate | train | evaluate | graph | plot | status | study | race |
generate | export-top. Parsing, printing.

Every expected failure is one line on stderr and exit code 2: a bad argument (argparse), a
bad config, file or run directory (``Rein2Error``). Anything else is a bug: its traceback is
shown, with a line asking to report it, and the exit code is 1.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shlex
import signal
import sys
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from rein2_tiers.config.schema import MAX_EPISODES
from rein2_tiers.errors import ConfigError, Rein2Error, TrainingInterrupted, one_line
from rein2_tiers.race.cli import add_parser as add_race_parser
from rein2_tiers.race.cli import main as race_main
from rein2_tiers.stdout import StopPrintingOnFailure
from rein2_tiers.study.cli import add_parser as add_study_parser
from rein2_tiers.study.cli import main as study_main
from rein2_tiers.transfer.commands import add_parsers as add_transfer_parsers
from rein2_tiers.transfer.commands import export_top_main, generate_main

EXIT_USAGE = 2
SUMMARY_EVERY = 10.0
"""Seconds between the one-line summaries ``rein2 train`` prints under its progress bar."""
EXIT_BUG = 1
ISSUES_LINE = (
    "rein2: this is a bug in rein2_tiers, not in your input; please report it with the traceback above"
)
GRAPH_SUFFIXES = (".png", ".svg", ".pdf", ".dot")


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (``rein2 train: error: argument --seed: ...``)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _integer(minimum: int, maximum: int | None = None) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum or (maximum is not None and value > maximum):
            bound = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
            raise argparse.ArgumentTypeError(f"expected an integer {bound}, got {text}")
        return value

    parse.__name__ = "integer"
    return parse


def _folder(text: str) -> str:
    """``--out`` / ``--resume``: a folder; an empty string (``--out ""``) would mean the cwd unseen."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a folder, got an empty string")
    return text


def _output(suffixes: tuple[str, ...]) -> Callable[[str], str]:
    """An output file: a known suffix (it picks the format), in a folder that exists."""

    def parse(text: str) -> str:
        path = Path(text)
        if path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(
                f"{text!r} must end in {', '.join(suffixes)} (the suffix picks the format)"
            )
        if not path.parent.is_dir():
            raise argparse.ArgumentTypeError(f"folder {str(path.parent)!r} of {text!r} does not exist")
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"{text!r} is a folder, not a file")
        return text

    parse.__name__ = "output file"
    return parse


def _version() -> str:
    """The installed distribution's version (the package's own ``__init__`` is above every layer)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("rein2_tiers")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "(not installed)"


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="rein2", description="REIN-2: RL agents that generate prepared RL agents.")
    parser.add_argument("--version", action="version", version=f"rein2 {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("validate", help="check a config and show the hierarchy and its cost; runs nothing")
    p.add_argument("config")

    p = sub.add_parser(
        "train",
        help="train a hierarchy and export its prepared agents",
        description="Train CONFIG in a new run directory, or continue one: --resume RUN_DIR alone "
        "continues the run exactly as it was started (its config.json); a CONFIG or flags given with "
        "it are changes, checked against the run and said one line each.",
    )
    p.add_argument("config", nargs="?", default=None, help="a YAML config (optional with --resume)")
    p.add_argument("--seed", type=_integer(0), default=None, help="override the config's seed")
    p.add_argument("--meta-steps", type=_integer(1), default=None, help="override train.meta_steps")
    p.add_argument("--backend", default=None, help="override evaluation.backend")
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--out",
        type=_folder,
        default=None,
        help="parent folder of the run directory (default: train.out_dir)",
    )
    where.add_argument(
        "--resume",
        type=_folder,
        default=None,
        metavar="RUN_DIR",
        help="continue the unfinished run in RUN_DIR",
    )
    p.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="also print SB3's tables on stdout, at every rollout (CSV/TensorBoard keep them anyway)",
    )

    p = sub.add_parser("evaluate", help="score a prepared agent (an SB3 zip) with SB3's evaluate_policy")
    p.add_argument("path")
    p.add_argument("--env", required=True, help="gymnasium env id, e.g. CartPole-v1")
    p.add_argument(
        "--kwargs",
        default=None,
        metavar="JSON",
        help="the env's kwargs as a JSON object, e.g. a family member's: '{\"force_sign\": -1}'",
    )
    p.add_argument("--episodes", type=_integer(1, MAX_EPISODES), default=100)
    p.add_argument("--seed", type=_integer(0), default=0)
    p.add_argument("--algo", default=None, help="SB3 algorithm of the zip (default: read from the zip)")
    p.add_argument(
        "--trust",
        action="store_true",
        help="load with SB3's own load(), which unpickles objects from the zip: only for files you trust",
    )

    p = sub.add_parser("graph", help="draw the hierarchy (PNG, SVG or PDF via matplotlib, or DOT)")
    p.add_argument("config")
    p.add_argument(
        "-o",
        "--output",
        required=True,
        type=_output(GRAPH_SUFFIXES),
        help="FILE.png, FILE.svg, FILE.pdf or FILE.dot",
    )

    p = sub.add_parser("plot", help="learning curves of runs or study trials, against meta- and inner steps")
    p.add_argument("inputs", nargs="+", metavar="RUN_OR_TRIAL", help="run directories or study trial CSVs")
    p.add_argument("-o", "--output", required=True, help="FILE.png, FILE.svg or FILE.pdf")
    p.add_argument("--paper", action="append", default=[], metavar="ENV/ALGO", help="e.g. CartPole-v1/PPO")
    p.add_argument("--baseline", nargs="+", default=[], metavar="CSV", help="env_steps,score[,seed,algo]")
    p.add_argument("--band", choices=["minmax", "std"], default="minmax", help="band over seeds")
    p.add_argument(
        "--smooth", type=_integer(1), default=None, help="moving average in points (default: auto)"
    )
    p.add_argument("--title", default=None)
    p.add_argument(
        "--leaf", action="append", default=[], metavar="NAME",
        help="only these leaves of a factory's logs (repeatable); one-leaf logs are always drawn",
    )  # fmt: skip

    add_study_parser(sub)
    add_transfer_parsers(sub)
    add_race_parser(sub)

    p = sub.add_parser("status", help="say whether a run directory is finished, unfinished or in use")
    p.add_argument("run_dir")
    return parser


def _validate(args: argparse.Namespace) -> int:
    from rein2_tiers.config import load_config
    from rein2_tiers.overview import describe
    from rein2_tiers.run import check_backend

    cfg = load_config(args.config)
    if sys.stderr.isatty():  # its seconds are torch's imports and SB3's constructors: say so, to a person
        print(
            f"checking {args.config}: building every learner with SB3 (nothing is trained or evaluated) ...",
            file=sys.stderr,
            flush=True,
        )
    text = describe(cfg)
    check_backend(cfg)
    print(text)
    return 0


def _before_the_run(signum: int, frame: object) -> None:
    """SIGINT / SIGTERM before ``train()`` takes over the signals (imports, config): nothing written yet."""
    raise TrainingInterrupted(signum, "", None, restart=True)


def _train(args: argparse.Namespace) -> int:
    import threading

    if threading.current_thread() is not threading.main_thread():  # signals reach the main thread only
        return _train_run(args)
    previous = {sig: signal.signal(sig, _before_the_run) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _train_run(args)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _train_run(args: argparse.Namespace) -> int:
    with contextlib.redirect_stdout(StopPrintingOnFailure(sys.stdout)):
        return _train_printing(args)


def _train_printing(args: argparse.Namespace) -> int:
    from rein2_tiers.run import train

    seed, meta_steps = args.seed, args.meta_steps  # train() applies them, as for any API call
    if args.resume is not None:
        from rein2_tiers.resume_config import resume_config

        cfg, changes = resume_config(
            args.resume,
            args.config,
            seed=args.seed,
            meta_steps=args.meta_steps,
            backend=args.backend,
            verbose=args.verbose,
        )
        for line in changes:
            print(f"resume: {line}")
        seed = meta_steps = None  # already in cfg, checked against the run
    elif args.config is None:
        raise ConfigError("config", "give a YAML config to train, or --resume RUN_DIR to continue a run")
    else:
        from rein2_tiers.config import load_config
        from rein2_tiers.run import with_overrides

        cfg = with_overrides(load_config(args.config), backend=args.backend)
    from rein2_tiers.run import FinishedRunResult

    try:
        result = train(
            cfg,
            seed=seed,
            meta_steps=meta_steps,
            verbose=args.verbose,
            out_dir=args.out,
            resume=args.resume,
            out_label="--out" if args.out else None,
            summary_every=SUMMARY_EVERY,
        )
    except TrainingInterrupted as stop:
        if stop.restart:
            how = f"run it again with: {shlex.join(['rein2', 'train', *sys_argv_tail(args)])}"
        elif stop.meta_steps is None:
            how = f"start it afresh with: {resume_command(args, stop.run_dir)}"
        else:
            how = f"continue it with: {resume_command(args, stop.run_dir)}"
        print(f"rein2 train: {stop}; {how}", file=sys.stderr)  # one line
        return stop.exit_code
    if isinstance(result, FinishedRunResult):
        print(
            f"run {args.resume} is finished ({result.meta_steps} meta-steps, result.json exists): "
            "nothing to resume"
        )
    print(result.summary())
    return 0


def sys_argv_tail(args: argparse.Namespace) -> list[str]:
    """The ``train`` arguments as given (the command that restarts a run stopped before it began)."""
    parts = [args.config] if args.config is not None else []
    for flag, value in (
        ("--seed", args.seed),
        ("--meta-steps", args.meta_steps),
        ("--backend", args.backend),
        ("--out", args.out),
        ("--resume", args.resume),
    ):
        if value is not None:
            parts += [flag, str(value)]
    return parts + (["-v"] if args.verbose else [])


def resume_command(args: argparse.Namespace, run_dir: str) -> str:
    """The command that continues the run as printed: ``rein2 train --resume RUN_DIR`` (its
    ``config.json`` holds the config and overrides it runs with, changes on resume included)."""
    from rein2_tiers.resume_config import continue_command

    return continue_command(run_dir, verbose=args.verbose)


def _json_object(flag: str, text: str | None) -> dict[str, Any]:
    """A flag's JSON object ({} when not given); a ConfigError naming the flag otherwise."""
    if text is None:
        return {}
    try:
        value = json.loads(text)
    except ValueError as err:
        raise ConfigError(flag, f"not JSON: {text!r} ({err})") from None
    if not isinstance(value, dict):
        raise ConfigError(flag, f"want a JSON object of env kwargs, got {text!r}")
    return value


def _evaluate(args: argparse.Namespace) -> int:
    from rein2_tiers.run import evaluate_prepared
    from rein2_tiers.rundir import unfinished_note

    kwargs = _json_object("--kwargs", args.kwargs)
    mean, std = evaluate_prepared(
        args.path, args.env, args.episodes, args.seed, args.algo, trust=args.trust, env_kwargs=kwargs
    )
    note = unfinished_note(Path(args.path))
    if note:
        print(f"rein2 evaluate: note: {note}", file=sys.stderr)
    env = f"{args.env} {json.dumps(kwargs, sort_keys=True)}" if kwargs else args.env
    print(f"{args.path} on {env}: {mean:.2f} ± {std:.2f} over {args.episodes} episodes")
    return 0


def _graph(args: argparse.Namespace) -> int:
    from rein2_tiers.config import load_config
    from rein2_tiers.overview import draw

    cfg = load_config(args.config)
    try:
        draw(cfg, args.output)
    except OSError as err:
        raise ConfigError("argument -o/--output", f"cannot write {args.output!r}: {err.strerror}") from None
    print(f"wrote {args.output}")
    return 0


def _plot(args: argparse.Namespace) -> int:
    from rein2_tiers.plot import plot

    opts = {"paper": args.paper, "baselines": args.baseline, "band": args.band, "smooth": args.smooth}
    opts["leaves"] = args.leaf
    try:
        out = plot(args.inputs, args.output, title=args.title, **opts)
    except OSError as err:
        raise ConfigError("argument -o/--output", f"cannot write {args.output!r}: {err.strerror}") from None
    print(f"wrote {out}")
    return 0


def _status(args: argparse.Namespace) -> int:
    from rein2_tiers.rundir import describe_status

    print(describe_status(Path(args.run_dir)))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
    except SystemExit as stop:  # argparse: --help (0) or a usage error (2, already printed)
        return int(stop.code or 0)
    handlers = {
        "validate": _validate,
        "train": _train,
        "evaluate": _evaluate,
        "graph": _graph,
        "plot": _plot,
        "status": _status,
        "study": study_main,
        "generate": generate_main,
        "export-top": export_top_main,
        "race": race_main,
    }
    try:
        return handlers[args.command](args)
    except Rein2Error as err:
        print(f"rein2 {args.command}: error: {one_line(str(err))}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:  # a second Ctrl-C (the first one stops at a safe point), or outside a run
        print(f"rein2 {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `rein2 validate x.yaml | head -1`: the reader left, nothing went wrong
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 0
    except Exception:
        traceback.print_exc()
        print(ISSUES_LINE, file=sys.stderr)
        return EXIT_BUG


if __name__ == "__main__":
    sys.exit(main())
