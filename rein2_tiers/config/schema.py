"""The configuration schema: every key, its type, default and meaning.

These pydantic models are both the YAML schema and the Python API. They are frozen and
forbid unknown keys; numbers are strict, so a YAML ``1e-3`` (which PyYAML reads as the
string ``'1e-3'``) is an error that names its path instead of a silent string.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from rein2_tiers.config.bounds import (  # re-exported: the schema is where callers look
    MAX_ACTION,
    MAX_EPISODE_STEPS,
    MAX_EPISODES,
    MAX_N_ENVS,
    MAX_STEPS,
    TORCH_THREADS,
    NodeId,
)
from rein2_tiers.config.bounds import MAX_ID_LENGTH as MAX_ID_LENGTH
from rein2_tiers.config.bounds import check_node_id as check_node_id
from rein2_tiers.config.context import ContextConfig
from rein2_tiers.config.learner import Frozen as _Frozen
from rein2_tiers.config.learner import LearnerConfig as LearnerConfig  # re-exported

LogFormat = Literal["stdout", "csv", "tensorboard", "log", "json"]
"""An SB3 logger output format."""


def _default_log_formats() -> list[LogFormat]:
    return ["csv", "tensorboard"]


class EnvConfig(_Frozen):
    """The gymnasium env of a leaf. In YAML, a bare string is shorthand for ``{id: ...}``."""

    id: str = Field(description="gymnasium env id, e.g. CartPole-v1")
    kwargs: dict[str, Any] = Field(default_factory=dict, description="passed to gymnasium.make")

    @model_validator(mode="before")
    @classmethod
    def _from_string(cls, data: Any) -> Any:
        return {"id": data} if isinstance(data, str) else data

    @field_validator("kwargs")
    @classmethod
    def _bounded(cls, kwargs: dict[str, Any]) -> dict[str, Any]:
        steps = kwargs.get("max_episode_steps")
        if steps is not None and (
            not isinstance(steps, int) or isinstance(steps, bool) or not 1 <= steps <= MAX_EPISODE_STEPS
        ):
            raise ValueError(
                f"max_episode_steps must be an integer in [1, {MAX_EPISODE_STEPS:,}] (every evaluation "
                f"episode must end), got {steps!r}"
            )
        if kwargs.get("render_mode") is not None:
            raise ValueError(
                f"render_mode {kwargs['render_mode']!r}: rein2 evaluates agents without rendering; drop it"
            )
        return kwargs


class ReferenceScores(_Frozen):
    """Scores that map a leaf's return to [0, 1] for per-env normalisation."""

    random: float = Field(allow_inf_nan=False, description="score of a random policy")
    solved: float = Field(allow_inf_nan=False, description="score at which the env counts as solved")

    @model_validator(mode="after")
    def _apart(self) -> ReferenceScores:
        if self.solved == self.random:
            raise ValueError(f"solved and random are both {self.random:g}: normalising would divide by zero")
        return self


class OuterConfig(_Frozen):
    """How a parent node acts on its children (its outer environment)."""

    horizon: int = Field(
        default=16, ge=1, le=MAX_EPISODE_STEPS, description="outer episode length in meta-steps"
    )
    action_mode: Literal["absolute", "offset"] = Field(
        default="offset",
        description="absolute: weight = scale*a; offset: weight = initial weight + scale*a",
    )
    action_scale: float = Field(
        default=1.0,
        gt=0,
        le=MAX_ACTION,
        allow_inf_nan=False,
        description="scale of the action (weight = scale*a)",
    )
    action_bound: float = Field(
        default=1.0,
        gt=0,
        le=MAX_ACTION,
        allow_inf_nan=False,
        description="half-width of the action Box (weight = scale*a, a within +-bound). SB3 clips "
        "samples to the Box, so a policy whose mean leaves it draws one agent over and over (zero "
        "gradient); for agents that only an action's direction matters to (a linear argmax "
        "Q-network, absolute mode), a wide bound such as 100 keeps those corners out of reach",
    )
    aggregate: Literal["mean", "min", "weighted"] = Field(
        default="mean", description="how the children's scores become one reward"
    )
    child_weights: dict[str, Annotated[float, Field(ge=0, allow_inf_nan=False)]] | None = Field(
        default=None, description="per-child weights for aggregate: weighted (finite, >= 0, not all 0)"
    )
    normalize: bool = Field(
        default=False, description="normalise each child's score: (score-random)/(solved-random)"
    )
    scale_by_obs_bounds: bool = Field(
        default=False,
        description="leaf children: each first-layer weight's action scale is divided by half the "
        "width of its input's observation bounds (where finite), so the generated weights act as on "
        "observations rescaled to [-1, 1] (MountainCar's velocity spans +-0.07); the network and "
        "its export are unchanged",
    )
    act_every: int = Field(
        default=1,
        ge=1,
        le=MAX_EPISODE_STEPS,
        description="train.schedule simultaneous: a factory agent chooses a new action every this many "
        "factory steps and holds it in between (e.g. over its children's whole rollout)",
    )
    hold_score: Literal["mean", "last", "improvement"] = Field(
        default="mean",
        description="with act_every > 1: the agent's reward over a hold is the mean, the last, or the "
        "improvement (last - first) of its rewards over those steps",
    )
    shared_action: bool = Field(
        default=False,
        description="every child reads the same action (children need subsets of one size): one "
        "generated vector for a family of interchangeable children, so a new child can join",
    )
    observation: Literal["difference", "zeros", "state"] = Field(
        default="difference",
        description="what the parent observes: difference = the paper's a_t - a_(t-1) (as weights); "
        "zeros = a constant (the outer MDP as a bandit); state = the last action and each child's last "
        "score (normalised by its reference scores where known)",
    )

    @model_validator(mode="after")
    def _weights_sum(self) -> OuterConfig:
        if self.child_weights and not math.fsum(self.child_weights.values()) > 0:
            raise ValueError("child_weights are all 0: the weighted reward would divide by zero")
        return self


class NodeConfig(_Frozen):
    """One learner in the hierarchy."""

    id: NodeId = Field(
        description="unique node name (letters, digits, '_', '-', '.'): it names the node's files"
    )
    learner: LearnerConfig = Field(description="the SB3 algorithm of the node")
    env: EnvConfig | None = Field(default=None, description="leaves only: the inner env")
    trainable: bool = Field(
        default=True, description="meta-learners with a parent: also learn from their own reward"
    )
    outer: OuterConfig = Field(default_factory=OuterConfig, description="meta-learners only")
    seed_name: str | None = Field(
        default=None,
        min_length=1,
        description="derive this node's initial weights and its parent's subset from this name instead "
        "of its id: nodes with one seed_name (and parents with one seed_name) start identical",
    )
    reference: ReferenceScores | None = Field(
        default=None, description="leaves only: override the built-in normalisation scores"
    )
    context: ContextConfig | None = Field(
        default=None,
        description="a meta-learner over one leaf only: a conditioned top, trained on one copy of its "
        "outer env per family member and observing each through the task's context",
    )


DEFAULT_FRACTION = 0.01
"""The paper's RBV: 1 % of the child's weights."""


class StrategyConfig(_Frozen):
    """Which of the child's weights the parent writes (the paper's RBV and friends)."""

    name: str = Field(default="random", description="random, layerwise, output_first, full")
    fraction: float | None = Field(
        default=DEFAULT_FRACTION,
        gt=0,
        le=1,
        description="share of the child's weights (the paper's RBV: 1 %)",
    )
    size: int | None = Field(
        default=None,
        ge=1,
        le=MAX_STEPS,
        description="exact number of weights (instead of fraction, which it overrides)",
    )

    @model_validator(mode="after")
    def _one_of(self) -> StrategyConfig:
        if self.size is not None and self.fraction not in (None, DEFAULT_FRACTION):
            raise ValueError("give either fraction or size, not both")
        if self.size is None and self.fraction is None:
            raise ValueError("give fraction or size")
        return self


class EdgeConfig(_Frozen):
    """parent -> child: the parent's action writes the child's weight subset."""

    parent: NodeId = Field(description="id of the writing node")
    child: NodeId = Field(description="id of the written node")
    strategy: StrategyConfig = Field(default_factory=StrategyConfig, description="which weights are written")


class HierarchyConfig(_Frozen):
    """The forest of learners."""

    nodes: list[NodeConfig] = Field(min_length=1, description="every learner, leaves included")
    edges: list[EdgeConfig] = Field(default_factory=list, description="parent -> child links; a forest")


class EvaluationConfig(_Frozen):
    """How generated agents are scored."""

    backend: str = Field(default="vector", description="serial, vector or ray")
    episodes: int = Field(
        default=10, ge=1, le=MAX_EPISODES, description="N: greedy episodes per generated agent"
    )
    recheck_episodes: int = Field(
        default=20,
        ge=0,
        le=MAX_EPISODES,
        description="fresh episodes that confirm a new best agent (0: none, the best agent is the best "
        "screened one)",
    )
    final_episodes: int = Field(
        default=100, ge=1, le=MAX_EPISODES, description="fresh episodes that score the best agent at the end"
    )
    handover_episodes: int = Field(
        default=0,
        ge=0,
        le=MAX_EPISODES,
        description="rein2 race only: once the referee has turned a hand-over down, fresh episodes, "
        "charged to REIN-2, whose mean a screened hit must bring to the threshold before it is handed "
        "over. 0: every screened hit is handed over",
    )
    screen_max_steps: int | None = Field(
        default=None,
        ge=1,
        le=MAX_EPISODE_STEPS,
        description="stop screening and re-check episodes after this many steps (never longer than the "
        "env's own limit): hopeless Acrobot agents cost this instead of 500. The final score plays the "
        "whole env. A cut at which a truncated episode still reaches the env's threshold is refused",
    )
    screen_reset_bounds: list[float] | None = Field(
        default=None,
        description="screening and re-check episodes start from states drawn uniformly in [low, high], "
        "as gymnasium's classic-control reset(options={low, high}) draws them (CartPole-v1's own start is "
        "[-0.05, 0.05]): a harder start that agents which only balance from easy states fail more often "
        "than solvers. The final score and the race's referee play the env's own start",
    )
    batch_rollouts: bool = Field(
        default=True,
        description="meta-learner children scored by a rollout of their own outer env (trainable: false "
        "middle nodes under the only learning node): pool all their rollout steps into one backend call "
        "per meta-step where their observations ignore scores (zeros, difference), else one call per "
        "rollout step for all of them; false = one call per rollout step per child. Same results",
    )
    address: str | None = Field(default=None, description="ray only: cluster address")
    num_workers: int = Field(default=2, ge=1, le=MAX_N_ENVS, description="ray only: number of actors")

    @field_validator("screen_reset_bounds")
    @classmethod
    def _ordered(cls, bounds: list[float] | None) -> list[float] | None:
        if bounds is not None and not (
            len(bounds) == 2 and all(map(math.isfinite, bounds)) and bounds[0] < bounds[1]
        ):
            raise ValueError(f"must be two finite numbers [low, high] with low < high, got {bounds}")
        return bounds


class TrainConfig(_Frozen):
    """Run length, schedule, logging and checkpoints."""

    meta_steps: int = Field(default=1000, ge=1, le=MAX_STEPS, description="meta-steps of the top learners")
    block_steps: int = Field(
        default=64, ge=1, le=MAX_STEPS, description="factory: meta-steps one agent trains before the next"
    )
    checkpoint_every: int = Field(
        default=250, ge=1, le=MAX_STEPS, description="meta-steps between checkpoints"
    )
    n_envs: int = Field(
        default=1,
        ge=1,
        le=MAX_N_ENVS,
        description="two tiers only: SB3 n_envs of the meta-learner; its n outer-env copies' agents are "
        "evaluated as one population batch per step, and each copy's step counts as a meta-step",
    )
    schedule: Literal["round_robin", "simultaneous"] = Field(
        default="round_robin",
        description="factory: round_robin = agents learn in turn, block_steps each, the others only act; "
        "simultaneous = every agent learns at every factory step (no mid-run checkpoints)",
    )
    frozen: list[str] = Field(
        default_factory=list,
        description="factory agents that never learn: they act with their initial deterministic policy "
        "(e.g. a top frozen at its initial weights, as a control)",
    )
    out_dir: str = Field(default="runs", description="parent folder of run directories")
    log_formats: list[LogFormat] = Field(
        default_factory=_default_log_formats,
        description="SB3 logger outputs; stdout (SB3's tables at every rollout) is set by "
        "train(verbose=True) or rein2 train -v, whatever this list says",
    )
    progress_bar: bool = Field(default=True, description="show a progress bar over meta-steps")
    torch_threads: int = Field(
        default=TORCH_THREADS,
        ge=1,
        le=1024,
        description="torch threads while the run trains (set by train() for the run, then restored; "
        "OMP_NUM_THREADS does not change it): part of the run, since another count gives other floats",
    )
    memory_limit_gb: float = Field(
        default=8.0,
        gt=0,
        le=1e6,
        allow_inf_nan=False,
        description="refuse a run whose memory, estimated from the config before anything is built "
        "(parameters, replay and rollout buffers, weight copies), is above this many GB",
    )


class RunConfig(_Frozen):
    """A whole run: the hierarchy plus evaluation and training settings."""

    name: str = Field(
        default="rein2",
        min_length=1,
        description="run name; the run directory is out_dir/name (a folder name: no '/', not '.' or '..')",
    )
    seed: int = Field(default=0, ge=0, description="seeds models, weight subsets and evaluation episodes")
    hierarchy: HierarchyConfig = Field(description="the learners and who writes whose weights")
    evaluation: EvaluationConfig = Field(
        default_factory=EvaluationConfig, description="how agents are scored"
    )
    train: TrainConfig = Field(default_factory=TrainConfig, description="run length, logs, checkpoints")

    @field_validator("name")
    @classmethod
    def _folder_name(cls, name: str) -> str:
        if name in (".", "..") or any(c in name for c in "/\\\0"):
            raise ValueError(f"{name!r} is not a folder name (no '/', '\\', not '.' or '..')")
        if len(name.encode()) > 200:
            raise ValueError(f"{len(name.encode())} bytes is too long for a folder name (at most 200)")
        odd = next((c for c in name if not c.isprintable()), None)  # a newline, U+202E (bidi) ...
        if odd is not None:
            raise ValueError(f"{name!r} holds U+{ord(odd):04X}: a run name is printable text (one line)")
        return name

    @model_validator(mode="after")
    def _one_decaying_learner(self) -> RunConfig:
        """A decay follows SB3's progress through one ``learn()``; factory blocks would restart it."""
        decaying = [n.id for n in self.hierarchy.nodes if n.learner.learning_rate_decay_to is not None]
        if leaves := [n.id for n in self.hierarchy.nodes if n.env is not None and n.id in decaying]:
            raise ValueError(f"learning_rate_decay_to on leaf {leaves[0]!r}: leaves are written, not trained")
        metas = [n for n in self.hierarchy.nodes if n.env is None]
        if decaying and len(metas) > 1:
            raise ValueError(
                f"learning_rate_decay_to on {decaying[0]!r}: a factory of {len(metas)} meta-learners learns "
                "in blocks, and each block would restart the decay; use it in a two-tier run"
            )
        return self

    @model_validator(mode="after")
    def _population(self) -> RunConfig:
        batch = self.train.n_envs * self.evaluation.episodes
        if batch > MAX_EPISODES:
            raise ValueError(
                f"train.n_envs x evaluation.episodes = {batch:,} episodes run at once; "
                f"at most {MAX_EPISODES:,}"
            )
        return self
