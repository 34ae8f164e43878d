"""The children a parent writes: leaves (scored by greedy episodes) and meta-learners.

Each child owns its :class:`~rein2_tiers.strategies.EdgeSubset` (which of its weights the
parent writes, and where in the parent's action) and, unless an SB3 model holds them, its
own flat weight vector, so several copies of one outer environment (SB3 ``n_envs > 1``)
generate and score independent agents.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from rein2_tiers.config.schema import EnvConfig, OuterConfig, ReferenceScores
from rein2_tiers.evaluation.base import EvalJob
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.strategies import EdgeSubset
from rein2_tiers.types import OuterLike, WeightHolder


@dataclass(eq=False)
class LeafChild:
    """An inner learner: its score is the mean return of N greedy episodes."""

    node: str
    env: EnvConfig
    spec: MLPSpec
    weights: np.ndarray
    subset: EdgeSubset
    reference: ReferenceScores | None = None
    input_signs: np.ndarray | None = None
    """Set by a ``probe_equivariant`` context: the task's sign per observation dimension. Each write
    then multiplies the first layer's input weights by it: the agent written for the unflipped task,
    seen through the flips. Only for a parent that writes every weight (each write starts afresh)."""

    @property
    def env_id(self) -> str | None:
        return self.env.id

    def current(self) -> np.ndarray:
        """The child's weights at its subset's indices, as they are now."""
        return self.weights[self.subset.indices]

    def write(self, values: np.ndarray) -> None:
        self.subset.write(self.weights, values)
        if self.input_signs is not None:
            n_in, n_out = self.spec.layers[0]  # torch layout: (out, in) row-major, then the bias
            self.weights[: n_in * n_out].reshape(n_out, n_in)[:] *= self.input_signs

    def agent(self, values: np.ndarray) -> np.ndarray:
        """The full weight vector that writing ``values`` gives, the child left as it is."""
        other = self.copy()
        other.write(values)
        return other.weights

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
    outer: OuterLike
    subset: EdgeSubset
    own_weights: np.ndarray | None = None
    learner: WeightHolder | None = None
    reference: ReferenceScores | None = field(default=None)
    last_rollout: dict[str, dict[str, Any]] | None = field(default=None, repr=False)
    """The leaves of the latest rollout (see :func:`rollout_leaves`), for the run's records."""

    @property
    def env_id(self) -> str | None:
        return None

    @property
    def weights(self) -> np.ndarray:
        if self.learner is not None:
            return self.learner.get_flat()
        assert self.own_weights is not None
        return self.own_weights

    def current(self) -> np.ndarray:
        return self.weights[self.subset.indices]

    def write(self, values: np.ndarray) -> None:
        if self.learner is not None:
            self.learner.write_subset(self.subset.indices, values)
        else:
            assert self.own_weights is not None
            self.subset.write(self.own_weights, values)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.spec.act(self.weights, obs[None])[0]

    def copy(self) -> MetaChild:
        """The same child with its own weights and its own copy of its outer env."""
        if self.learner is not None:
            raise ValueError(f"{self.node!r} keeps its weights in its SB3 model: copies would share them")
        assert self.own_weights is not None
        copy_outer = getattr(self.outer, "copy", None)
        if copy_outer is None:
            raise TypeError(f"the outer env of {self.node!r} cannot be copied")
        return replace(self, own_weights=self.own_weights.copy(), outer=copy_outer())

    def rollout(self, seed: int) -> tuple[float, int]:
        """Mean reward of one deterministic outer episode, and the inner steps it cost.

        The reference path: one backend call per outer step. ``OuterEnv`` pools its children's
        rollouts instead (``envs.outer.rollout_plan``, same results) unless ``batch_rollouts`` is off.
        """
        obs, _ = self.outer.reset(seed=seed)
        rewards, steps, done = [], 0, False
        params = self.spec.unpack(self.weights)
        infos = []
        while not done:
            action = self.spec.forward(params, obs[None])[0]
            obs, reward, terminated, truncated, info = self.outer.step(action)
            rewards.append(float(reward))
            steps += int(info["inner_steps"])
            infos.append(info)
            done = terminated or truncated
        self.last_rollout = rollout_leaves(infos)
        return float(np.mean(rewards)), steps


Child = LeafChild | MetaChild


def rollout_leaves(infos: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """What a rollout did to the leaves below: each one's mean score over the rollout's steps, the
    inner steps it used and its last generated weights (``scores`` / ``child_steps`` / ``generated``).

    Lets a parent that scores a meta child by rollout record the leaves too (their best agents).
    """
    leaves = list(infos[-1]["generated"]) if infos else []
    return {
        "scores": {leaf: float(np.mean([info["scores"][leaf] for info in infos])) for leaf in leaves},
        "child_steps": {leaf: int(sum(int(info["child_steps"][leaf]) for info in infos)) for leaf in leaves},
        "generated": {leaf: infos[-1]["generated"][leaf] for leaf in leaves},
    }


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
