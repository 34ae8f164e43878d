"""A conditioned top as a node setting: the meta-learner writes one agent per task of a family.

A meta-learner with ``context`` trains on one copy of its outer env per member of ``members`` (its
one leaf child's env, with that member's kwargs); it observes each copy through the task's context
(``descriptor``: the task's kwargs as numbers, or ``probe``: a short open-loop episode on the task,
whose inner steps are charged) instead of its outer env's observation, so its one policy maps a
task to an agent for it (``rein2_tiers.envs.context_vec``, docs/guide/generate.md).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field


class ContextConfig(BaseModel):
    """What a conditioned top sees of each task, and the tasks it trains on."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    mode: Literal["descriptor", "probe", "probe_sign", "probe_equivariant"] = Field(
        description="descriptor (privileged: the task's kwargs), probe (a 2 x probe_steps open-loop "
        "episode on the task, charged), probe_sign (only the signs of the probe's features), "
        "probe_equivariant (the probe's magnitudes; the task's signs, read from the same episode, "
        "multiply the leaf's input weights: CartPole and Acrobot families, a leaf written whole)"
    )
    probe_steps: int = Field(default=5, ge=1, le=100, description="probe: pushes per direction")
    members: list[str | dict[str, Any]] = Field(
        min_length=1,
        description="the training tasks: names of the leaf env's family members, or its env kwargs",
    )
