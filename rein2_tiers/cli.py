"""The ``rein2`` command: validate | train | evaluate | graph | plot. Parsing and printing only."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from rein2_tiers.errors import Rein2Error

EXIT_USAGE = 2
SUMMARY_EVERY = 10.0
"""Seconds between the one-line summaries ``rein2 train`` prints under its progress bar."""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rein2", description="REIN-2: RL agents that generate prepared RL agents."
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("validate", help="check a config and show the hierarchy and its cost; runs nothing")
    p.add_argument("config")

    p = sub.add_parser("train", help="train a hierarchy and export its prepared agents")
    p.add_argument("config")
    p.add_argument("--seed", type=int, default=None, help="override the config's seed")
    p.add_argument("--meta-steps", type=int, default=None, help="override train.meta_steps")
    p.add_argument("--out", default=None, help="parent folder of the run directory (default: train.out_dir)")
    p.add_argument("--backend", default=None, help="override evaluation.backend")
    p.add_argument("--resume", default=None, metavar="RUN_DIR", help="continue the run in RUN_DIR")
    p.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="also print SB3's tables (CSV/TensorBoard keep them anyway)",
    )

    p = sub.add_parser("evaluate", help="score a prepared agent (an SB3 zip) with SB3's evaluate_policy")
    p.add_argument("path")
    p.add_argument("--env", required=True, help="gymnasium env id, e.g. CartPole-v1")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--algo", default="dqn", help="SB3 algorithm of the zip (default dqn)")

    p = sub.add_parser("graph", help="draw the hierarchy (PNG via matplotlib, or DOT)")
    p.add_argument("config")
    p.add_argument("-o", "--output", required=True, help="FILE.png, FILE.svg, FILE.pdf or FILE.dot")

    p = sub.add_parser("plot", help="learning curves of runs or study trials, against meta- and inner steps")
    p.add_argument("inputs", nargs="+", metavar="RUN_OR_TRIAL", help="run directories or study trial CSVs")
    p.add_argument("-o", "--output", required=True, help="FILE.png, FILE.svg or FILE.pdf")
    p.add_argument("--paper", action="append", default=[], metavar="ENV/ALGO", help="e.g. CartPole-v1/PPO")
    p.add_argument("--baseline", nargs="+", default=[], metavar="CSV", help="env_steps,score[,seed,algo]")
    p.add_argument("--band", choices=["minmax", "std"], default="minmax", help="band over seeds")
    p.add_argument("--smooth", type=int, default=None, help="moving average in points (default: auto)")
    p.add_argument("--title", default=None)
    return parser


def _validate(args: argparse.Namespace) -> int:
    from rein2_tiers.config import load_config
    from rein2_tiers.overview import describe

    print(describe(load_config(args.config)))
    return 0


def _train(args: argparse.Namespace) -> int:
    from rein2_tiers.config import load_config
    from rein2_tiers.run import train, with_overrides

    cfg = with_overrides(
        load_config(args.config),
        seed=args.seed,
        meta_steps=args.meta_steps,
        backend=args.backend,
        quiet=not args.verbose,
    )
    result = train(cfg, out_dir=args.out, resume=args.resume, summary_every=SUMMARY_EVERY)
    print(result.summary())
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from pathlib import Path

    from rein2_tiers.errors import ConfigError
    from rein2_tiers.run import evaluate_prepared

    if not Path(args.path).is_file():
        raise ConfigError("path", f"no prepared agent at {args.path}")
    try:
        mean, std = evaluate_prepared(args.path, args.env, args.episodes, args.seed, args.algo)
    except (ValueError, KeyError, OSError) as err:
        raise ConfigError("", f"cannot evaluate {args.path} on {args.env}: {err}") from None
    print(f"{args.path} on {args.env}: {mean:.2f} ± {std:.2f} over {args.episodes} episodes")
    return 0


def _graph(args: argparse.Namespace) -> int:
    from rein2_tiers.config import load_config
    from rein2_tiers.overview import draw

    draw(load_config(args.config), args.output)
    print(f"wrote {args.output}")
    return 0


def _plot(args: argparse.Namespace) -> int:
    from rein2_tiers.plot import plot

    opts = {"paper": args.paper, "baselines": args.baseline, "band": args.band, "smooth": args.smooth}
    out = plot(args.inputs, args.output, title=args.title, **opts)
    print(f"wrote {out}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    handlers = {"validate": _validate, "train": _train, "evaluate": _evaluate, "graph": _graph, "plot": _plot}
    try:
        return handlers[args.command](args)
    except Rein2Error as err:
        print(f"rein2 {args.command}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
