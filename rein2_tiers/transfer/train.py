"""Train a conditioned top over a family, and let it generate an agent for a task it never saw.

``train_top`` runs the top's SB3 algorithm on one outer env per training member (per-child actions
from one shared policy, reward = that child's score) and records, per vectorised step, every task's
generated-agent score and the inner steps spent so far (probes included): the pre-training cost.
``generate`` is zero-shot generation: the task's context (a probe is charged) -> the top's
deterministic action -> the agent it names.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from rein2_tiers.evaluation import Backend
from rein2_tiers.transfer.build import (
    TransferConfig,
    build_top,
    conditioned_env,
    family,
    resolve,
    weights_for,
)
from rein2_tiers.transfer.vec import ContextVecEnv

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm


class Record(BaseCallback):
    """Per vectorised step: the inner steps so far and each task's generated-agent score."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[dict[str, float]] = []
        self.inner_steps = 0

    def _on_step(self) -> bool:
        infos: Sequence[Mapping[str, Any]] = self.locals["infos"]
        self.inner_steps += sum(int(info["inner_steps"]) for info in infos)
        scores = [float(next(iter(info["scores"].values()))) for info in infos]
        row = {"meta_steps": float(self.num_timesteps), "inner_steps": float(self.inner_steps)}
        row.update({f"task{i}": s for i, s in enumerate(scores)})
        row["mean"] = float(np.mean(scores))
        self.rows.append(row)
        return True


def train_top(
    cfg: TransferConfig, seed: int, meta_steps: int, backend: Backend, log: str | Path | None = None
) -> tuple[BaseAlgorithm, Record]:
    """The top trained for ``meta_steps`` (summed over the tasks) on ``cfg.members``, and its record."""
    tasks = [resolve(m, family(cfg).env_id) for m in cfg.members]
    env = conditioned_env(cfg, tasks, seed, backend)
    env.seed(seed)
    model = build_top(cfg, env, seed)
    record = Record()
    model.learn(total_timesteps=meta_steps, callback=record)
    if log is not None:
        write_rows(Path(log), record.rows)
    return model, record


def write_rows(path: Path, rows: Sequence[Mapping[str, float]]) -> None:
    """A record as CSV (one row per vectorised step)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, list(rows[0]) if rows else ["meta_steps"], lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)


def generate(
    cfg: TransferConfig, model: BaseAlgorithm, kwargs: Mapping[str, Any], seed: int, backend: Backend
) -> tuple[np.ndarray, int, ContextVecEnv | Any]:
    """Zero-shot: the agent the top names for task ``kwargs`` (leaf built with ``seed``).

    Returns the leaf's weights, the inner steps its context cost (the probe; 0 for a descriptor)
    and the single-task env (whose leaf scores the agent).
    """
    env = conditioned_env(cfg, [dict(kwargs)], seed, backend)
    env.seed(seed)
    obs = env.reset()
    cost = int(env.pending.sum()) if isinstance(env, ContextVecEnv) else 0
    if isinstance(env, ContextVecEnv):
        env.pending[:] = 0
    action, _ = model.predict(obs, deterministic=True)
    return weights_for(env, action[0]), cost, env
