"""One node's SB3 algorithm: the learner section of a node (``hierarchy.nodes[].learner``)."""

from __future__ import annotations

import itertools
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

from rein2_tiers.config.bounds import MAX_HIDDEN_WEIGHTS, MAX_LAYER


class Frozen(BaseModel):
    """The schema's models: frozen, no unknown keys, strict numbers."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class LearnerConfig(Frozen):
    """One node's SB3 algorithm."""

    algo: str = Field(description="registered algorithm: dqn, ppo, a2c, sac, td3, ddpg")
    policy: str = Field(default="MlpPolicy", description="SB3 policy name")
    net_arch: list[Annotated[int, Field(ge=1, le=MAX_LAYER)]] | None = Field(
        default=None, description="hidden layer sizes of the acting network; null = SB3's default"
    )
    kwargs: dict[str, Any] = Field(default_factory=dict, description="passed straight to the SB3 constructor")
    learning_rate_times_k: float | None = Field(
        default=None,
        gt=0,
        allow_inf_nan=False,
        description="meta-learners: learning rate x k (k = the node's action dimensions); SB3 gets "
        "learning_rate = this / k, which keeps PPO's per-update change bounded for any k (instead of "
        "kwargs.learning_rate)",
    )

    learning_rate_decay_to: float | None = Field(
        default=None,
        ge=0,
        le=1,
        allow_inf_nan=False,
        description="meta-learners: the learning rate falls linearly from its value to this fraction "
        "of it by the run's last meta-step (SB3's LinearSchedule), so late updates settle instead of "
        "drifting; null = constant. Needs a learning rate set here (kwargs.learning_rate or "
        "learning_rate_times_k) and one learning meta-learner in the run",
    )

    init_from: str | None = Field(
        default=None,
        description="an SB3 zip (e.g. a finished run's models/<node>.zip) whose network weights this "
        "node starts from (weights only, nothing unpickled); same algorithm and spaces",
    )

    @model_validator(mode="after")
    def _one_learning_rate(self) -> LearnerConfig:
        if self.learning_rate_times_k is not None and "learning_rate" in self.kwargs:
            raise ValueError("give either learning_rate_times_k or kwargs.learning_rate, not both")
        rate_here = self.learning_rate_times_k is not None or isinstance(
            self.kwargs.get("learning_rate"), int | float
        )
        if self.learning_rate_decay_to is not None and not rate_here:
            raise ValueError(
                "learning_rate_decay_to decays a learning rate given here: set kwargs.learning_rate "
                "(a number) or learning_rate_times_k"
            )
        sizes = self.net_arch or []
        hidden = sum(a * b for a, b in itertools.pairwise(sizes))
        if hidden > MAX_HIDDEN_WEIGHTS:
            raise ValueError(
                f"net_arch {sizes} has {hidden:,} weights between its hidden layers "
                f"({hidden * 4 / 1e9:.1f} GB of float32 per copy); at most {MAX_HIDDEN_WEIGHTS:,}"
            )
        return self
