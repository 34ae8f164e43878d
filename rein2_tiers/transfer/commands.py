"""The ``rein2 generate`` and ``rein2 export-top`` verbs: their arguments and printing.

Heavy imports (torch, SB3) happen inside the handlers, so ``rein2 --help`` stays fast.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any


def add_parsers(sub: Any) -> None:
    """Add ``generate`` and ``export-top`` to the ``rein2`` subcommands ``sub``."""
    p = sub.add_parser(
        "generate",
        help="a prepared agent for a new task from a trained conditioned top",
        description="Probe TASK, let TOP generate an agent for it, adapt within --budget inner steps if "
        "the zero-shot agent fails its confirmation (100 fresh episodes), and save the agent as an SB3 "
        "DQN zip. TOP: a bundled top (cartpole-family, acrobot-family), the run directory of a "
        "conditioned top trained by rein2 train, a directory written by rein2 export-top, or a top zip "
        "of the transfer-tops study function.",
    )
    p.add_argument("top", metavar="TOP", help="a bundled top's name, a run directory, a top directory or zip")
    p.add_argument(
        "--task", required=True, metavar="ENV_ID[:JSON]", help='e.g. CartPoleFamily-v0:{"length": 0.9}'
    )
    p.add_argument("--seed", type=int, default=0, help="seeds the task's leaf and every episode (default 0)")
    p.add_argument("--budget", type=int, default=None, help="inner steps the task may cost (default 20000)")
    p.add_argument("-o", "--output", required=True, metavar="AGENT.zip")

    p = sub.add_parser(
        "export-top",
        help="write a trained conditioned top as plain files (top.json + top.npz, no pickle)",
        description="Read a trained top (a rein2 train run directory, a transfer-tops study function "
        "zip with its record, a top directory or a bundled name) and write it as a top directory "
        "(top.json + top.npz) that rein2 generate loads without unpickling.",
    )
    p.add_argument("top", metavar="RUN_OR_ZIP")
    p.add_argument("-o", "--output", required=True, metavar="DIR")


def _one_thread() -> None:
    if "OMP_NUM_THREADS" not in os.environ:  # tiny nets: a second torch thread only contends
        import torch

        torch.set_num_threads(1)


def generate_main(args: argparse.Namespace) -> int:
    from rein2_tiers.transfer.generate import DEFAULT_BUDGET, generate

    _one_thread()
    budget = DEFAULT_BUDGET if args.budget is None else args.budget
    result = generate(args.top, args.task, out=args.output, seed=args.seed, budget=budget)
    print(result.summary())
    return 0


def export_top_main(args: argparse.Namespace) -> int:
    from rein2_tiers.errors import ConfigError
    from rein2_tiers.transfer.top_file import read_top, write_top

    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise ConfigError("-o/--output", f"{args.output!r} is a file, not a folder")
    if not out.parent.is_dir():
        raise ConfigError("-o/--output", f"folder {str(out.parent)!r} of {args.output!r} does not exist")
    top = read_top(args.top)
    write_top(top, out)
    size = sum(f.stat().st_size for f in out.iterdir() if f.is_file())
    print(f"wrote top {top.name} ({top.cfg.context}, {top.cfg.run.name}) to {out}: {size:,} bytes")
    return 0
