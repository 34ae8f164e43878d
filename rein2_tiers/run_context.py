"""What one training run carries: the one object the loop, its schedules and the checkpoint share.

Before it, ``loop.py`` and ``resume.py`` passed the same long parameter lists (run directory,
system, factory, trackers, meta-step log, models, the schedule's turn) and the checkpoint was a
lambda that read ``turn`` from the loop's closure. Now a schedule advances ``ctx.turn`` and the
checkpoint reads it from the context when it is taken.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from stable_baselines3.common.base_class import BaseAlgorithm

from rein2_tiers.config import RunConfig
from rein2_tiers.envs.factory import FactoryEnv
from rein2_tiers.training.recorder import MetaStepLog
from rein2_tiers.training.tracker import BestTracker
from rein2_tiers.wiring import System


@dataclass
class RunContext:
    """One run's live parts; ``log`` is opened after the restore (it starts from the restored state)."""

    run_dir: Path
    system: System
    factory: FactoryEnv | None  # the PettingZoo factory of a multi-agent hierarchy; None for one agent
    trackers: dict[str, BestTracker]  # per leaf: its best agent so far
    models: dict[str, BaseAlgorithm]  # per learning node: its SB3 model
    log: MetaStepLog | None = None
    turn: int = 0  # round-robin blocks run so far: whose turn is next (a resumed run continues it)

    @property
    def cfg(self) -> RunConfig:
        return self.system.cfg

    @property
    def meta_log(self) -> MetaStepLog:
        """The meta-step log, once opened (a checkpoint or an export before that is a bug)."""
        if self.log is None:
            raise RuntimeError("the meta-step log is not open yet")
        return self.log
