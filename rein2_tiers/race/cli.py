"""``rein2 race``: argv -> tasks and contestants (checked before anything runs) -> :func:`race` -> table."""

from __future__ import annotations

import argparse
import json
from typing import Any

from rein2_tiers.errors import ConfigError, Rein2Error

HELP = "race REIN-2 and baselines to a first confirmed solver, by env steps, under one referee"
EPILOG = """contestants: ppo a2c dqn ars (RL Zoo settings; ars needs sb3-contrib), cmaes cmaes_linear
(CMA-ES over the DQN Q-net REIN-2 writes; needs cma), drppo_zero drppo_ft (a saved domain-randomised
PPO, zero-shot or fine-tuned: family members only, see --dr-model), rein2:PATH or NAME=rein2:PATH
(REIN-2 with a two-tier config). The ars/cmaes extras: pip install 'rein2_tiers[bench]'."""


def add_parser(sub: Any) -> None:
    """Add ``race`` to the ``rein2`` subparsers."""
    p = sub.add_parser("race", help=HELP, description=HELP, epilog=EPILOG)
    p.add_argument(
        "--env", nargs="+", default=["CartPole-v1"], metavar="ENV",
        help="gymnasium env ids, family member names (mirror, acro-mirror, ...), or a family id + --kwargs",
    )  # fmt: skip
    p.add_argument(
        "--kwargs", default=None, metavar="JSON", help="member kwargs of the family env given as --env"
    )
    p.add_argument("--contestants", nargs="+", default=["ppo", "a2c", "dqn"], metavar="NAME")
    p.add_argument(
        "--seeds", nargs="+", type=int, default=None,
        help="run seeds (default 10 11 12); with --from-results, only these seeds' rows",
    )  # fmt: skip
    p.add_argument("--budget", type=int, default=200_000, help="env steps per run (default 200000)")
    p.add_argument("--every", type=int, default=2500, help="env steps between checkpoints (default 2500)")
    p.add_argument("--out", default=None, help="folder for results.csv and per-seed JSON/curves (resumable)")
    p.add_argument("--workers", type=int, default=1, help="runs at once (at most 2)")
    p.add_argument("--dr-model", default=None, help="drppo_*: a PPO zip, or a folder of drppo_seed<k>.zip")
    p.add_argument("--verbose", action="store_true", help="every checkpoint's score on stderr")
    p.add_argument(
        "--from-results",
        nargs="+",
        default=None,
        metavar="CSV",
        help="race nothing: read these results.csv files (seed sets of earlier races, pooled) and print "
        "their table and the --paired lines",
    )
    p.add_argument(
        "--paired", default=None, metavar="REF",
        help="after the race, every other contestant against REF over the same seeds: ratio of medians, "
        "its 95%% bootstrap interval and a paired permutation test (confirmed and all-in steps)",
    )  # fmt: skip


def env_kwargs(text: str | None) -> dict[str, Any] | None:
    """``--kwargs JSON``: a JSON object of env kwargs, None when not given; a ConfigError otherwise."""
    if text is None:
        return None
    try:
        value = json.loads(text)
    except ValueError as err:
        raise ConfigError("--kwargs", f"not JSON: {text!r} ({err})") from None
    if not isinstance(value, dict):
        raise ConfigError("--kwargs", f"want a JSON object of env kwargs, got {text!r}")
    return value


def main(args: argparse.Namespace) -> int:
    """Check every input, race, print the table; exit 0."""
    from pydantic import ValidationError

    from rein2_tiers.race.api import RaceArgs, run_race
    from rein2_tiers.race.table import table

    if args.from_results:
        return pooled(args)
    fields = {k: v for k, v in vars(args).items() if k in RaceArgs.model_fields and v is not None}
    names = [c.split("=", 1)[0] if "=" in c else c for c in args.contestants]
    if args.paired is not None and args.paired not in names:
        raise Rein2Error(f"--paired {args.paired!r}: not a contestant of this race ({', '.join(names)})")
    try:
        race_args = RaceArgs(**{**fields, "kwargs": env_kwargs(args.kwargs)})
    except ValidationError as err:
        first = err.errors()[0]
        raise Rein2Error(f"--{'-'.join(map(str, first['loc']))}: {first['msg']}") from None
    results = run_race(race_args, log=lambda line: print(line, flush=True))
    print()
    print(table(results))
    if args.paired is not None:
        from rein2_tiers.race.paired import paired

        print()
        for comparison in paired(results, args.paired):
            print(comparison.line())
    if race_args.out is not None:
        print(f"\nwrote {race_args.out / 'results.csv'}")
    return 0


def pooled(args: argparse.Namespace) -> int:
    """``--from-results``: the table and paired lines of earlier races' results, nothing run."""
    from pathlib import Path

    from rein2_tiers.race.paired import paired
    from rein2_tiers.race.run import read_csv
    from rein2_tiers.race.table import table

    results = read_csv([Path(p) for p in args.from_results])
    if args.seeds is not None:
        wanted = set(args.seeds)
        results = [r for r in results if r["seed"] in wanted]
    if not results:
        among = "" if args.seeds is None else " for --seeds " + " ".join(map(str, args.seeds))
        raise Rein2Error(f"--from-results: no rows{among} in {', '.join(args.from_results)}")
    print(table(results))
    if args.paired is not None:
        if args.paired not in {r["algo"] for r in results}:
            files = ", ".join(args.from_results)
            raise Rein2Error(f"--paired {args.paired!r}: no such contestant in {files}")
        print()
        for comparison in paired(results, args.paired):
            print(comparison.line())
    return 0
