"""The race's arguments as one typed object: what ``rein2 race`` parses and a study's ``run: race`` names.

:func:`run_race` checks every input first (tasks, contestants and their extras: a
:class:`~rein2_tiers.errors.Rein2Error` naming the problem before anything is written), then races.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator

from rein2_tiers.errors import Rein2Error
from rein2_tiers.race.contestants import Contestant, parse_contestant
from rein2_tiers.race.run import race
from rein2_tiers.race.task import Task, resolve_task


class RaceArgs(BaseModel):
    """Tasks x contestants x seeds, the budget and checkpoint spacing in env steps, where results go."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    env: list[str] = Field(default=["CartPole-v1"], min_length=1, description="env ids or member names")
    kwargs: dict[str, Any] | None = Field(default=None, description="member kwargs of the family env in env")
    contestants: list[str] = Field(default=["ppo", "a2c", "dqn"], min_length=1)
    seeds: list[int] = Field(default=[10, 11, 12], min_length=1)
    budget: int = Field(default=200_000, gt=0, description="env steps per run")
    every: int = Field(default=2500, gt=0, description="env steps between checkpoints")
    out: Path | None = Field(default=None, description="results.csv and per-seed JSON/curves")
    workers: int = Field(default=1, ge=1, le=2)
    dr_model: Path | None = Field(default=None, description="drppo_*: a PPO zip or a folder of them")
    verbose: bool = False

    @field_validator("env", "contestants", mode="before")
    @classmethod
    def _one_or_many(cls, value: Any) -> Any:
        return [value] if isinstance(value, str) else value


def checked(args: RaceArgs) -> tuple[list[Task], list[Contestant]]:
    """The tasks and contestants of ``args``; a Rein2Error for the first bad one."""
    tasks = [resolve_task(env, args.kwargs) for env in args.env]
    contestants = [parse_contestant(c) for c in args.contestants]
    names = [c.name for c in contestants]
    if len(set(names)) != len(names):
        raise Rein2Error(f"contestants: a name twice in {names}")
    return tasks, contestants


def run_race(args: RaceArgs, log: Callable[[str], None] = lambda _: None) -> list[dict[str, Any]]:
    """Every (task, contestant, seed) of ``args``: one result dict each (finished ones read back)."""
    tasks, contestants = checked(args)
    return race(
        tasks, contestants, args.seeds, args.budget, args.every, args.out,
        workers=args.workers, verbose=args.verbose, dr_model=args.dr_model, log=log,
    )  # fmt: skip
