"""The children a parent writes: leaves (scored by greedy episodes) and meta-learners.

Each child keeps its own flat weight vector, so several copies of one outer environment
(SB3 ``n_envs > 1``) generate and score independent agents.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from rein2_tiers.config.schema import EnvConfig, OuterConfig, ReferenceScores
from rein2_tiers.evaluation.base import EvalJob
from rein2_tiers.learners.forward import MLPSpec

if TYPE_CHECKING:
    from rein2_tiers.envs.outer import OuterEnv
    from rein2_tiers.learners.sb3 import SB3Learner

# Built-in (random policy, solved) scores for per-env normalisation (DESIGN.md).
REFERENCE_SCORES: dict[str, ReferenceScores] = {
    "CartPole-v1": ReferenceScores(random=22.0, solved=475.0),
    "Acrobot-v1": ReferenceScores(random=-500.0, solved=-100.0),
    "MountainCar-v0": ReferenceScores(random=-200.0, solved=-110.0),
}


@dataclass(eq=False)
class LeafChild:
    """An inner learner: its score is the mean return of N greedy episodes."""

    node: str
    env: EnvConfig
    spec: MLPSpec
    weights: np.ndarray
    indices: np.ndarray
    reference: ReferenceScores | None = None

    def subset(self) -> np.ndarray:
        return self.weights[self.indices]

    def write(self, values: np.ndarray) -> None:
        self.weights[self.indices] = values

    def job(self, seeds: Sequence[int] | npt.NDArray[np.integer[Any]]) -> EvalJob:
        return EvalJob(self.env, self.spec, self.weights.copy(), tuple(int(s) for s in seeds), self.node)

    def copy(self) -> LeafChild:
        """The same child (subset, env, spec) with its own weight vector."""
        return replace(self, weights=self.weights.copy())


@dataclass(eq=False)
class MetaChild:
    """A meta-learner child: scored by running its deterministic policy on its own outer env.

    When ``learner`` is set (a trainable node of the factory), the SB3 model holds the
    weights and the parent's write goes straight into it.
    """

    node: str
    spec: MLPSpec
    outer: OuterEnv
    indices: np.ndarray
    own_weights: np.ndarray | None = None
    learner: SB3Learner | None = None
    reference: ReferenceScores | None = field(default=None)

    @property
    def weights(self) -> np.ndarray:
        if self.learner is not None:
            return self.learner.get_flat()
        assert self.own_weights is not None
        return self.own_weights

    def subset(self) -> np.ndarray:
        return self.weights[self.indices]

    def write(self, values: np.ndarray) -> None:
        if self.learner is not None:
            self.learner.write_subset(self.indices, values)
        else:
            assert self.own_weights is not None
            self.own_weights[self.indices] = values

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.spec.act(self.weights, obs[None])[0]

    def copy(self) -> MetaChild:
        """The same child with its own weights and its own copy of its outer env."""
        if self.learner is not None:
            raise ValueError(f"{self.node!r} keeps its weights in its SB3 model: copies would share them")
        assert self.own_weights is not None
        return replace(self, own_weights=self.own_weights.copy(), outer=self.outer.copy())

    def rollout(self, seed: int) -> tuple[float, int]:
        """Mean reward of one deterministic outer episode, and the inner steps it cost."""
        obs, _ = self.outer.reset(seed=seed)
        rewards, steps, done = [], 0, False
        params = self.spec.unpack(self.weights)
        while not done:
            action = self.spec.forward(params, obs[None])[0]
            obs, reward, terminated, truncated, info = self.outer.step(action)
            rewards.append(float(reward))
            steps += int(info["inner_steps"])
            done = terminated or truncated
        return float(np.mean(rewards)), steps


Child = LeafChild | MetaChild


def normalize(score: float, reference: ReferenceScores | None, env_id: str | None) -> float:
    """(score - random) / (solved - random), with built-in references for classic control."""
    ref = reference or (REFERENCE_SCORES.get(env_id) if env_id else None)
    if ref is None:
        return score
    return (score - ref.random) / (ref.solved - ref.random)


def aggregate(scores: Mapping[str, float], cfg: OuterConfig) -> float:
    """One reward from the children's (possibly normalised) scores."""
    values = np.array(list(scores.values()), dtype=np.float64)
    if cfg.aggregate == "min":
        return float(values.min())
    if cfg.aggregate == "weighted":
        assert cfg.child_weights is not None
        w = np.array([cfg.child_weights.get(name, 0.0) for name in scores])
        return float((w * values).sum() / w.sum())
    return float(values.mean())
