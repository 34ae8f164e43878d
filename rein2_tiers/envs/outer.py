"""The outer environment: the paper's conversion layer, one parent acting on its children.

``step(action)``: write the action into each child's weight subset, score every child
(leaves by greedy episodes through the backend, meta-learners by a deterministic rollout
of their own outer env), reward = aggregate of the scores, observation = the difference
between this generated subset and the previous one (``s_t = a_t - a_{t-1}``).

Meta-learner children are rolled out batched (``batch_rollouts``, the default): every child's
rollout is an evaluation plan (``envs/plans.py``) and the step pools them, so step ``t`` of all
rollouts goes to the backend as one population; a child whose observations do not depend on
scores (``zeros``, ``difference``) and whose children are leaves computes its whole action
sequence first and sends ALL its rollout steps at once, so such a parent's step is one backend
call. ``batch_rollouts=False`` keeps the reference path (``MetaChild.rollout``: one call per
rollout step); both give identical results, bit for bit (tests/test_rollout_batch.py).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from rein2_tiers.config.references import normalize
from rein2_tiers.config.schema import OuterConfig
from rein2_tiers.envs.children import Child, LeafChild, MetaChild, aggregate, rollout_leaves
from rein2_tiers.envs.plans import Plan, gather, run_plan
from rein2_tiers.errors import EvaluationError
from rein2_tiers.evaluation.base import SEED_HIGH, Backend, EvalJob, EvalResult

StepTuple = tuple[np.ndarray, float, bool, bool, dict[str, Any]]


@dataclass
class Prepared:
    """One prepared step: what ``finish`` needs once its evaluations are back.

    Held per step (not on the env) so a rollout can prepare all its steps before scoring any.
    """

    values: np.ndarray  # the generated subset values, every child's in action order
    prev: np.ndarray  # the previous step's values (the ``difference`` observation's a_{t-1})
    last_action: np.ndarray  # the clipped action (the ``state`` observation)
    seeds: np.ndarray
    jobs: list[EvalJob]


class OuterEnv(gym.Env[np.ndarray, np.ndarray]):
    """A gymnasium env whose actions, in +-``action_bound`` (1 by default), are the children's subset weights.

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
        batch_rollouts: bool = True,
    ) -> None:
        if not children:
            raise ValueError(f"node {node!r} has no children to act on")
        self.node = node
        self.children = list(children)
        self.cfg = cfg
        self.backend = backend
        self.episodes = episodes
        self.batch_rollouts = batch_rollouts
        start = 0
        for child in self.children:  # the subsets tile the action in order, or all read its start
            if child.subset.action.start != (0 if cfg.shared_action else start):
                raise ValueError(f"the subset of {child.node!r} does not follow its siblings' in the action")
            start = child.subset.action.stop
        self._initial = np.concatenate([c.subset.initial for c in self.children]).astype(np.float32)
        size = max(c.subset.action.stop for c in self.children)
        bound = cfg.action_bound
        self.action_space: gym.spaces.Box = gym.spaces.Box(-bound, bound, (size,), np.float32)
        self.observation_space: gym.spaces.Box = _observation_space(
            cfg, self._initial, len(self.children), size, max(c.subset.max_scale for c in self.children)
        )
        self._prev = self._initial.copy()
        self._last_action = np.zeros(size, np.float32)
        self._t = 0
        self._pending: Prepared | None = None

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
        return OuterEnv(self.node, children, self.cfg, self.backend, self.episodes, self.batch_rollouts)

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

    def step(self, action: np.ndarray) -> StepTuple:
        if self.batch_rollouts and self._rolled_out():
            return run_plan(self.step_plan(action), self.backend)
        return self.finish(self.backend.evaluate(self.prepare(action)))

    def prepare(self, action: np.ndarray) -> list[EvalJob]:
        """Write the generated weights into the children; return the leaf evaluation jobs."""
        self._pending = self._prepare(action)
        return self._pending.jobs

    def finish(
        self, results: Sequence[EvalResult], external: Mapping[str, tuple[float, int]] | None = None
    ) -> StepTuple:
        """Score the children (leaf ``results`` in order; ``external`` scores for meta children).

        Meta children without an ``external`` score are rolled out here, one after the other.
        """
        assert self._pending is not None, "finish() without prepare()"
        step, self._pending = self._pending, None
        return self._complete(step, results, external)

    def step_plan(self, action: np.ndarray) -> Plan[StepTuple]:
        """``step`` as an evaluation plan: leaf jobs and every meta child's rollout pooled."""
        step = self._prepare(action)
        metas = self._rolled_out()
        seed = int(step.seeds[0])
        results, rolled = yield from gather(step.jobs, [rollout_plan(c, seed) for c in metas])
        return self._complete(step, results, {c.node: r for c, r in zip(metas, rolled, strict=True)})

    @property
    def scores_blind(self) -> bool:
        """Whether a rollout's actions can be computed before any score is known.

        True when the observation ignores scores and every child is a leaf (a meta child's
        rollout would run on weights that later steps overwrite).
        """
        return self.cfg.observation != "state" and all(isinstance(c, LeafChild) for c in self.children)

    def _rolled_out(self) -> list[MetaChild]:
        return [c for c in self.children if isinstance(c, MetaChild)]

    def _prepare(self, action: np.ndarray) -> Prepared:
        action = np.asarray(action, dtype=np.float32).reshape(self.action_space.shape)
        if not np.all(np.isfinite(action)):
            raise EvaluationError(f"node {self.node!r} received a NaN or inf action")
        self._last_action = np.clip(action, -self.cfg.action_bound, self.cfg.action_bound)
        values = self.weights_for(action)
        for child in self.children:
            child.write(values[child.subset.action])
        seeds = self.np_random.integers(0, SEED_HIGH, size=self.episodes)
        self._seeds = seeds  # the latest step's evaluation seeds (read by tests)
        jobs = [c.job(seeds) for c in self.children if isinstance(c, LeafChild)]
        return Prepared(values, self._prev, self._last_action, seeds, jobs)

    def _complete(
        self,
        step: Prepared,
        results: Sequence[EvalResult],
        external: Mapping[str, tuple[float, int]] | None,
    ) -> StepTuple:
        """Score a prepared step, then move to the next one."""
        scores, child_steps = self._scores(step, results, external)
        reward = aggregate(self._reward_scores(scores), self.cfg)
        obs, truncated = self._advance(step, scores)
        info = self._info(step, scores, child_steps, reward)
        for child in self._rolled_out():  # the leaves below a child rolled out just now, for the records
            if child.last_rollout is not None:
                for key in ("scores", "child_steps", "generated"):
                    info[key] = {**info[key], **child.last_rollout[key]}
                child.last_rollout = None
        return obs, reward, False, truncated, info

    def _scores(
        self,
        step: Prepared,
        results: Sequence[EvalResult],
        external: Mapping[str, tuple[float, int]] | None,
    ) -> tuple[dict[str, float], dict[str, int]]:
        """Each child's raw score and inner steps, in child order."""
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
                score, used = child.rollout(int(step.seeds[0]))
            scores[child.node] = score
            child_steps[child.node] = int(used)
        return scores, child_steps

    def _advance(self, step: Prepared, scores: Mapping[str, float] | None) -> tuple[np.ndarray, bool]:
        """Move to the next step: its observation, and whether the episode is truncated."""
        obs = self._observe(step, scores)
        self._prev = step.values
        self._t += 1
        return obs.astype(np.float32), self._t >= self.cfg.horizon

    def _info(
        self, step: Prepared, scores: dict[str, float], child_steps: dict[str, int], reward: float
    ) -> dict[str, Any]:
        return {
            "scores": scores,
            "inner_steps": sum(child_steps.values()),
            "child_steps": child_steps,
            "generated": {job.name: job.weights for job in step.jobs},  # the copies that were scored
            "reward": reward,
        }

    def _observe(self, step: Prepared, scores: Mapping[str, float] | None) -> np.ndarray:
        """The parent's next observation (``outer.observation``); ``state`` needs the scores."""
        mode = self.cfg.observation
        if mode == "zeros":
            return np.zeros(self.observation_space.shape, np.float32)
        if mode == "state":
            assert scores is not None
            last = [_score_feature(normalize(scores[c.node], c.reference, c.env_id)) for c in self.children]
            return np.concatenate([step.last_action, np.asarray(last, np.float32)]).astype(np.float32)
        return np.clip(step.values - step.prev, self.observation_space.low, self.observation_space.high)

    def _reward_scores(self, scores: dict[str, float]) -> dict[str, float]:
        if not self.cfg.normalize:
            return scores
        return {c.node: normalize(scores[c.node], c.reference, c.env_id) for c in self.children}


def rollout_plan(child: MetaChild, seed: int) -> Plan[tuple[float, int]]:
    """``child.rollout(seed)`` as an evaluation plan: the same seeds, weights, scores and end state.

    With a scores-blind outer env the whole episode is prepared first (every step's weights
    written, seeds drawn, observation computed: none needs a score) and ALL its jobs go out in
    one yield; otherwise one yield per step (the children's rollouts pooled in lockstep).
    """
    outer = child.outer
    if not isinstance(outer, OuterEnv):  # some other OuterLike: its own, unbatched rollout
        return child.rollout(seed)
    obs, _ = outer.reset(seed=seed)
    params = child.spec.unpack(child.weights)
    rewards: list[float] = []
    steps, done = 0, False
    infos: list[dict[str, Any]] = []
    if not outer.scores_blind:
        while not done:
            action = child.spec.forward(params, obs[None])[0]
            obs, reward, terminated, truncated, info = yield from outer.step_plan(action)
            rewards.append(float(reward))
            steps += int(info["inner_steps"])
            infos.append(info)
            done = terminated or truncated
        child.last_rollout = rollout_leaves(infos)
        return float(np.mean(rewards)), steps
    prepared: list[Prepared] = []
    while not done:
        step = outer._prepare(child.spec.forward(params, obs[None])[0])
        obs, done = outer._advance(step, None)
        prepared.append(step)
    results = yield [job for step in prepared for job in step.jobs]
    pos = 0
    for step in prepared:
        scores, child_steps = outer._scores(step, results[pos : pos + len(step.jobs)], None)
        pos += len(step.jobs)
        rewards.append(float(aggregate(outer._reward_scores(scores), outer.cfg)))
        steps += sum(child_steps.values())
        infos.append(
            {
                "scores": scores,
                "child_steps": child_steps,
                "generated": {j.name: j.weights for j in step.jobs},
            }
        )
    child.last_rollout = rollout_leaves(infos)
    return float(np.mean(rewards)), steps


STATE_SCORE_BOUND = 10.0
"""``observation: state`` clips each child's (normalised) last score to +-this bound."""


def _score_feature(score: float) -> float:
    return float(np.clip(score, -STATE_SCORE_BOUND, STATE_SCORE_BOUND))


def _observation_space(
    cfg: OuterConfig, initial: np.ndarray, n_children: int, n_actions: int, scale: float
) -> gym.spaces.Box:
    """Finite bounds for each observation kind (the checkers insist on them)."""
    size = initial.size
    if cfg.observation == "zeros":
        # One constant entry: the policy's input carries nothing, so its size need not grow with k.
        return gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    if cfg.observation == "state":
        low = np.concatenate([np.full(n_actions, -cfg.action_bound), np.full(n_children, -STATE_SCORE_BOUND)])
        return gym.spaces.Box(low.astype(np.float32), -low.astype(np.float32), dtype=np.float32)
    scale *= cfg.action_bound
    bound = 2.0 * scale
    if cfg.action_mode == "absolute":
        bound = scale + max(scale, float(np.abs(initial).max()))
    return gym.spaces.Box(-bound, bound, (size,), np.float32)
