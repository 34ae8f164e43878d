"""Contestants by name: what ``--contestants`` accepts, and which function races each one.

``ppo``, ``a2c``, ``dqn``, ``ars`` (RL Zoo settings), ``cmaes``, ``cmaes_linear`` (CMA-ES over
REIN-2's Q-net), ``drppo_zero`` / ``drppo_ft`` (a saved domain-randomised PPO, zero-shot or
fine-tuned) and ``rein2:PATH`` (REIN-2 with the two-tier config at PATH, named ``rein2_<stem>``;
``NAME=rein2:PATH`` names it).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rein2_tiers.errors import Rein2Error
from rein2_tiers.race.extras import require
from rein2_tiers.race.sb3 import SB3_ALGOS

BASELINES = (*SB3_ALGOS, "cmaes", "cmaes_linear", "drppo_zero", "drppo_ft")


@dataclass(frozen=True)
class Contestant:
    """A contestant's name (its results files) and kind; ``config`` for REIN-2."""

    name: str
    kind: str
    config: Path | None = None


def parse_contestant(text: str) -> Contestant:
    """``ppo`` | ``rein2:PATH`` | ``NAME=rein2:PATH``; a :class:`Rein2Error` naming the problem."""
    name, sep, rest = text.partition("=")
    spec = rest if sep else text
    if spec.startswith("rein2:"):
        path = Path(spec[len("rein2:") :])
        if not path.is_file():
            raise Rein2Error(f"contestant {text!r}: no config file {str(path)!r}")
        return Contestant(name if sep else f"rein2_{path.stem}", "rein2", path)
    if sep or spec not in BASELINES:
        raise Rein2Error(f"contestant {text!r}: choose from {', '.join(BASELINES)} or rein2:PATH")
    require(spec)
    return Contestant(spec, spec)
