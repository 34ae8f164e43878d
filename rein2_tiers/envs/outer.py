"""The outer environment: the paper's conversion layer, one parent acting on its children.

``step(action)``: write the action into each child's weight subset, score every child
(leaves by greedy episodes through the backend, meta-learners by a deterministic rollout
of their own outer env), reward = aggregate of the scores, observation = the difference
between this generated subset and the previous one (``s_t = a_t - a_{t-1}``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from rein2_tiers.config.references import normalize
from rein2_tiers.config.schema import OuterConfig
from rein2_tiers.envs.children import Child, LeafChild, aggregate
from rein2_tiers.errors import EvaluationError
from rein2_tiers.evaluation.base import SEED_HIGH, Backend, EvalJob, EvalResult


class OuterEnv(gym.Env[np.ndarray, np.ndarray]):
    """A gymnasium env whose actions, in [-1, 1], are weights of the children's subsets.

    ``info`` carries ``scores`` (raw score per child), ``inner_steps`` (inner-environment
    steps this meta-step consumed, the sum of ``child_steps``: per child, the steps of its
    whole subtree), ``generated`` (each leaf's full weight vector) and ``reward`` (the step's
    reward as a Python float).
    Evaluation seeds come from ``self.np_random``, so ``reset(seed=s)`` fixes the run.

    Everything is injected: the children (each owning its ``EdgeSubset``: which weights, where in
    the action, initial values, action mode), the config and the evaluation backend.
    ``get_state()`` / ``set_state()`` capture what changes between steps (for checkpoints).
    """

    # Not a ClassVar (RUF012's advice): gymnasium's ``Env`` declares ``metadata`` as an instance
    # variable, which mypy will not let a ClassVar override. It stays on the class, as in
    # gymnasium's own envs, so it can be read without an instance.
    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012

    def __init__(
        self,
        node: str,
        children: Sequence[Child],
        cfg: OuterConfig,
        backend: Backend,
        episodes: int,
    ) -> None:
        if not children:
            raise ValueError(f"node {node!r} has no children to act on")
        self.node = node
        self.children = list(children)
        self.cfg = cfg
        self.backend = backend
        self.episodes = episodes
        start = 0
        for child in self.children:  # the subsets tile the action in order, or all read its start
            if child.subset.action.start != (0 if cfg.shared_action else start):
                raise ValueError(f"the subset of {child.node!r} does not follow its siblings' in the action")
            start = child.subset.action.stop
        self._initial = np.concatenate([c.subset.initial for c in self.children]).astype(np.float32)
        size = max(c.subset.action.stop for c in self.children)
        self.action_space: gym.spaces.Box = gym.spaces.Box(-1.0, 1.0, (size,), np.float32)
        self.observation_space: gym.spaces.Box = _observation_space(
            cfg, self._initial, len(self.children), size
        )
        self._prev = self._initial.copy()
        self._last_action = np.zeros(size, np.float32)
        self._t = 0

    def weights_for(self, action: np.ndarray) -> np.ndarray:
        """The subset values an action generates, every child's in action order."""
        action = np.asarray(action)
        return np.concatenate([c.subset.values(action) for c in self.children])

    def copy(self) -> OuterEnv:
        """An independent copy, as SB3's ``n_envs`` needs.

        Same subsets, config, backend and initial weights; its children own their weight
        vectors. It is unseeded until its first ``reset(seed=...)``.
        """
        children = [child.copy() for child in self.children]
        for child in children:
            child.write(child.subset.initial)
        return OuterEnv(self.node, children, self.cfg, self.backend, self.episodes)

    def get_state(self) -> dict[str, Any]:
        """What changes between two steps: RNG, step count, last action and generated weights.

        Plain data (JSON values and numpy arrays), restored by :meth:`set_state`. Children whose
        weights an SB3 model holds are not included (the model's own checkpoint has them).
        """
        return {
            "rng": self.np_random.bit_generator.state,
            "t": self._t,
            "prev": self._prev.copy(),
            "last_action": self._last_action.copy(),
            "weights": {
                c.node: c.weights.copy()
                for c in self.children
                if isinstance(c, LeafChild) or c.learner is None
            },
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a :meth:`get_state` result (the env must have been reset or seeded once)."""
        self.np_random.bit_generator.state = state["rng"]
        self._t = int(state["t"])
        self._prev = np.asarray(state["prev"], np.float32).copy()
        self._last_action = np.asarray(state["last_action"], np.float32).copy()
        for child in self.children:
            saved = state["weights"].get(child.node)
            if saved is not None:
                child.weights[:] = saved

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self._t = 0
        self._prev = self._initial.copy()
        self._last_action = np.zeros(self.action_space.shape, np.float32)
        return np.zeros(self.observation_space.shape, np.float32), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        return self.finish(self.backend.evaluate(self.prepare(action)))

    def prepare(self, action: np.ndarray) -> list[EvalJob]:
        """Write the generated weights into the children; return the leaf evaluation jobs."""
        action = np.asarray(action, dtype=np.float32).reshape(self.action_space.shape)
        if not np.all(np.isfinite(action)):
            raise EvaluationError(f"node {self.node!r} received a NaN or inf action")
        self._last_action = np.clip(action, -1.0, 1.0)
        self._values = self.weights_for(action)
        for child in self.children:
            child.write(self._values[child.subset.action])
        self._seeds = self.np_random.integers(0, SEED_HIGH, size=self.episodes)
        self._jobs = [c.job(self._seeds) for c in self.children if isinstance(c, LeafChild)]
        return self._jobs

    def finish(
        self, results: Sequence[EvalResult], external: Mapping[str, tuple[float, int]] | None = None
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Score the children (leaf ``results`` in order; ``external`` scores for meta children)."""
        leaf_results = iter(results)
        scores: dict[str, float] = {}
        child_steps: dict[str, int] = {}
        for child in self.children:
            if isinstance(child, LeafChild):
                result = next(leaf_results)
                score, used = result.mean, result.steps
            elif external is not None and child.node in external:
                score, used = external[child.node]
            else:
                score, used = child.rollout(int(self._seeds[0]))
            scores[child.node] = score
            child_steps[child.node] = int(used)
        reward = aggregate(self._reward_scores(scores), self.cfg)
        obs = self._observe(scores)
        self._prev = self._values
        self._t += 1
        info = {
            "scores": scores,
            "inner_steps": sum(child_steps.values()),
            "child_steps": child_steps,
            "generated": {job.name: job.weights for job in self._jobs},  # the copies that were scored
            "reward": reward,
        }
        return obs.astype(np.float32), reward, False, self._t >= self.cfg.horizon, info

    def _observe(self, scores: dict[str, float]) -> np.ndarray:
        """The parent's next observation (``outer.observation``)."""
        mode = self.cfg.observation
        if mode == "zeros":
            return np.zeros(self.observation_space.shape, np.float32)
        if mode == "state":
            last = [_score_feature(normalize(scores[c.node], c.reference, c.env_id)) for c in self.children]
            return np.concatenate([self._last_action, np.asarray(last, np.float32)]).astype(np.float32)
        return np.clip(self._values - self._prev, self.observation_space.low, self.observation_space.high)

    def _reward_scores(self, scores: dict[str, float]) -> dict[str, float]:
        if not self.cfg.normalize:
            return scores
        return {c.node: normalize(scores[c.node], c.reference, c.env_id) for c in self.children}


STATE_SCORE_BOUND = 10.0
"""``observation: state`` clips each child's (normalised) last score to +-this bound."""


def _score_feature(score: float) -> float:
    return float(np.clip(score, -STATE_SCORE_BOUND, STATE_SCORE_BOUND))


def _observation_space(
    cfg: OuterConfig, initial: np.ndarray, n_children: int, n_actions: int
) -> gym.spaces.Box:
    """Finite bounds for each observation kind (the checkers insist on them)."""
    size = initial.size
    if cfg.observation == "zeros":
        # One constant entry: the policy's input carries nothing, so its size need not grow with k.
        return gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    if cfg.observation == "state":
        low = np.concatenate([-np.ones(n_actions), np.full(n_children, -STATE_SCORE_BOUND)])
        return gym.spaces.Box(low.astype(np.float32), -low.astype(np.float32), dtype=np.float32)
    bound = 2.0 * cfg.action_scale
    if cfg.action_mode == "absolute":
        bound = cfg.action_scale + max(cfg.action_scale, float(np.abs(initial).max()))
    return gym.spaces.Box(-bound, bound, (size,), np.float32)
