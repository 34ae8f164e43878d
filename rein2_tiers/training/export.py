"""The output of a run: each leaf's best generated agent as a plain SB3 zip, plus ``result.json``.

The final figure is the best agent re-scored on fresh episodes (its screening score is
optimistic); the episode seeds are recorded so SB3's ``evaluate_policy`` can reproduce it.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm

from rein2_tiers.errors import RunDirError
from rein2_tiers.evaluation.base import Backend
from rein2_tiers.learners.sb3 import SB3Learner
from rein2_tiers.rundir import RESULT, write_json_atomic
from rein2_tiers.training.tracker import BestTracker


@dataclass
class LeafResult:
    """The prepared agent of one leaf."""

    leaf: str
    env_id: str
    mean: float
    std: float
    episodes: int
    path: str
    seeds: list[int]


@dataclass
class NodeResult:
    """How one node did over the run.

    ``reward_start`` / ``reward_end``: mean reward of its first / last ``window`` meta-steps
    (meta-learners; None for leaves); ``best``: its best reward (meta-learners) or best
    confirmed score (leaves); ``inner_steps``: inner-env steps its subtree consumed.
    """

    node: str
    reward_start: float | None
    reward_end: float | None
    best: float | None
    inner_steps: int


@dataclass
class RunResult:
    """What ``train()`` returns: figures, per-node results, prepared agents and the trained models."""

    run_dir: Path
    meta_steps: int
    inner_steps: int
    wall_time: float
    leaves: dict[str, LeafResult]
    nodes: dict[str, NodeResult] = field(default_factory=dict)
    models: dict[str, Any] = field(default_factory=dict, repr=False)
    """The trained SB3 model of every learning node (``BaseAlgorithm``), by node id."""

    def summary(self) -> str:
        lines = [
            f"run {self.run_dir}: {self.meta_steps} meta-steps, {self.inner_steps} inner-env steps, "
            f"{self.wall_time:.1f} s"
        ]
        for r in self.leaves.values():
            lines.append(
                f"  prepared {r.leaf} ({r.env_id}): {r.mean:.2f} ± {r.std:.2f} over {r.episodes} "
                f"fresh episodes -> {r.path}"
            )
        return "\n".join(lines)

    @classmethod
    def read(cls, run_dir: Path) -> RunResult:
        """The result of a finished run, from its ``result.json``."""
        try:
            data = json.loads((run_dir / RESULT).read_text())
            leaves = {k: LeafResult(**v) for k, v in data["leaves"].items()}
            nodes = {k: NodeResult(**v) for k, v in data.get("nodes", {}).items()}
            return cls(run_dir, data["meta_steps"], data["inner_steps"], data["wall_time"], leaves, nodes)
        except (OSError, ValueError, KeyError, TypeError) as err:
            raise RunDirError(f"{run_dir / RESULT} is unreadable ({type(err).__name__}: {err})") from None

    def write(self) -> None:
        """``run_dir/result.json``, atomically: the figures of the run and of every prepared agent.

        Its presence is what makes a run finished (``rein2_tiers.rundir``), so it is written last.
        """
        data = {
            "meta_steps": self.meta_steps,
            "inner_steps": self.inner_steps,
            "wall_time": self.wall_time,
            "leaves": {k: asdict(v) for k, v in self.leaves.items()},
            "nodes": {k: asdict(v) for k, v in self.nodes.items()},
        }
        write_json_atomic(self.run_dir / RESULT, data)


ACT_ONLY = ("buffer_size", "learning_starts")
"""Settings a leaf is built with only to act (``learners.sb3.build_model``: no replay buffer)."""


def training_settings(model: BaseAlgorithm, configured: Mapping[str, Any]) -> dict[str, Any]:
    """What the prepared zip carries so ``DQN.load(zip, env=env).learn(...)`` fine-tunes sensibly.

    The leaf's configured value of each act-only setting, else SB3's default (a 1-entry replay
    buffer would make a fine-tune nonsense). Unless configured, exploration starts at its final
    epsilon: the agent is prepared, and a random warm-up would throw away what it was given.
    """
    import inspect

    params = inspect.signature(type(model).__init__).parameters
    settings = {
        key: configured.get(key, params[key].default)
        for key in ACT_ONLY
        if key in params and params[key].default is not inspect.Parameter.empty
    }
    if "exploration_initial_eps" in params and "exploration_initial_eps" not in configured:
        settings["exploration_initial_eps"] = model.exploration_final_eps  # type: ignore[attr-defined]
    return settings


def _save_for_training(model: BaseAlgorithm, path: Path, settings: Mapping[str, Any]) -> None:
    """``model.save(path)`` with ``settings`` in the zip; the live model keeps its own values."""
    before = {key: getattr(model, key) for key in settings}
    try:
        for key, value in settings.items():
            setattr(model, key, value)
        model.save(path)
    finally:
        for key, value in before.items():
            setattr(model, key, value)


def save_agent(learner: SB3Learner, weights: np.ndarray, path: Path, configured: Mapping[str, Any]) -> None:
    """``weights`` written into ``learner`` and saved as a plain SB3 zip at ``path`` (``.zip``) that
    ``load(...).learn(...)`` fine-tunes sensibly (``training_settings`` of the ``configured`` kwargs)."""
    learner.set_flat(weights)
    _save_for_training(learner.model, path, training_settings(learner.model, configured))


def export_prepared(
    learners: Mapping[str, SB3Learner],
    backend: Backend,
    trackers: dict[str, BestTracker],
    out: Path,
    episodes: int,
    configured: Mapping[str, Mapping[str, Any]] | None = None,
) -> dict[str, LeafResult]:
    """Score each leaf's best agent on ``episodes`` fresh episodes; save it as ``out/prepared/<leaf>.zip``.

    ``configured``: per leaf, its learner's ``kwargs`` from the config (see ``training_settings``).
    """
    (out / "prepared").mkdir(exist_ok=True)
    (out / "models").mkdir(exist_ok=True)
    results: dict[str, LeafResult] = {}
    for leaf, tracker in trackers.items():
        learner = learners[leaf]
        weights = tracker.best_weights if tracker.best_weights is not None else learner.get_flat()
        final, seeds = tracker.score(backend, weights, episodes, final=True)
        path = out / "prepared" / f"{leaf}.zip"
        save_agent(learner, weights, path, (configured or {}).get(leaf, {}))
        std = float(np.std(final.returns))
        env_id = tracker.whole_env.id
        results[leaf] = LeafResult(leaf, env_id, final.mean, std, len(final.returns), str(path), list(seeds))
    return results
