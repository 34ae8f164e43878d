"""A conditioned top's config and its live parts: per-task outer envs, the top, generated agents.

The YAML (``configs/transfer/factory_conditioned_*.yaml``) is an ordinary two-tier run config (a
meta-learner writing every weight of a linear Q-net, ``action_mode: absolute``) whose meta-learner has
a ``context`` (``descriptor`` or ``probe``, and the training ``members``): ``rein2 train`` trains it.
:class:`TransferConfig` is the view the race and ``rein2 generate`` read: the template without the
context, the context and the members. Task i's outer env is the template with the leaf's env kwargs
replaced by member i's.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rein2_tiers.config import RunConfig, load_config
from rein2_tiers.envs.children import LeafChild
from rein2_tiers.envs.context_vec import ContextVecEnv
from rein2_tiers.envs.outer import OuterEnv
from rein2_tiers.envs.outer_vec import OuterVecEnv
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import Backend
from rein2_tiers.evaluation.base import EvalJob
from rein2_tiers.hierarchy import roots
from rein2_tiers.inner.families import TaskFamily, family_of
from rein2_tiers.learners.sb3 import build_model
from rein2_tiers.wiring import build_system, derived_seed

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

Member = str | dict[str, Any]


class TransferConfig(BaseModel):
    """A conditioned top: the two-tier template, its context and the family members it trains on."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    run: RunConfig = Field(description="two-tier template: one meta-learner (the top) over one leaf")
    context: Literal["descriptor", "probe", "probe_sign", "probe_equivariant", "zeros"] = Field(
        description="the top's observation of a child: descriptor (privileged), probe (no descriptor; "
        "probe_sign: only the signs of its features; probe_equivariant: the magnitudes, its read signs "
        "applied to the leaf's inputs), "
        "zeros (an unconditioned top: the plain two-tier meta-learner, shared by all tasks)"
    )
    probe_steps: int = Field(default=5, ge=1, description="probe: pushes per direction (2k inner steps)")
    members: list[Member] = Field(min_length=1, description="training tasks: names or env kwargs")


def load_transfer(path: str | Path) -> TransferConfig:
    """The conditioned top of a run config YAML (:func:`transfer_view`), every problem one ``ConfigError``."""
    return transfer_view(load_config(path))


def transfer_view(run: RunConfig) -> TransferConfig:
    """A conditioned top's run config as the race reads it: the template (its meta-learner's
    ``context`` removed), the context and the members."""
    data = run.model_dump()
    metas = [n for n in data["hierarchy"]["nodes"] if n["env"] is None]
    if len(metas) != 1 or metas[0]["context"] is None:
        raise ConfigError("hierarchy.nodes", "not a conditioned top: its one meta-learner has no context")
    context = metas[0]["context"]
    metas[0]["context"] = None
    return TransferConfig(
        run=RunConfig.model_validate(data),
        context=context["mode"],
        probe_steps=context["probe_steps"],
        members=context["members"],
    )


def run_config(cfg: TransferConfig, seed: int, meta_steps: int) -> RunConfig:
    """The run config ``rein2 train`` trains ``cfg``'s top with: the template, its meta-learner's
    context (none for ``zeros``: the plain two-tier top on its one task), ``seed``, ``meta_steps``.

    PPO's minibatch is the whole rollout (``n_steps`` x the members), as :func:`build_top` sets it.
    """
    data = cfg.run.model_dump()
    (meta,) = [n for n in data["hierarchy"]["nodes"] if n["env"] is None]
    if cfg.context != "zeros":
        meta["context"] = {"mode": cfg.context, "probe_steps": cfg.probe_steps, "members": cfg.members}
        if meta["learner"]["algo"] == "ppo":
            kwargs = meta["learner"]["kwargs"]
            kwargs["batch_size"] = int(kwargs.get("n_steps", 2048)) * len(cfg.members)
    data["seed"] = seed
    data["train"].update(meta_steps=meta_steps, progress_bar=False, log_formats=["csv"])
    return RunConfig.model_validate(data)


def task_context(
    cfg: TransferConfig, kwargs: Mapping[str, Any], seed: int, backend: Backend
) -> tuple[ContextVecEnv | OuterVecEnv, np.ndarray, int]:
    """The single-task env of task ``kwargs`` (leaf built with ``seed``), the top's observation of
    it and the inner steps that observation cost (the probe; 0 for a descriptor), taken off the env."""
    env = conditioned_env(cfg, [dict(kwargs)], seed, backend)
    env.seed(seed)
    obs = env.reset()
    cost = int(env.pending.sum()) if isinstance(env, ContextVecEnv) else 0
    if isinstance(env, ContextVecEnv):
        env.pending[:] = 0
    return env, obs, cost


def generate_zero_shot(
    cfg: TransferConfig, model: BaseAlgorithm, kwargs: Mapping[str, Any], seed: int, backend: Backend
) -> tuple[np.ndarray, int, ContextVecEnv | OuterVecEnv]:
    """Zero-shot: the agent the top names for task ``kwargs`` (leaf built with ``seed``).

    Returns the leaf's weights, the inner steps its context cost (the probe; 0 for a descriptor)
    and the single-task env (whose leaf scores the agent).
    """
    env, obs, cost = task_context(cfg, kwargs, seed, backend)
    action, _ = model.predict(obs, deterministic=True)
    return weights_for(env, action[0]), cost, env


def leaf_env_id(run: RunConfig) -> str:
    """The template leaf's env id (it names the task family)."""
    leaves = [n for n in run.hierarchy.nodes if n.env is not None]
    if len(leaves) != 1 or leaves[0].env is None:
        raise ConfigError("run.hierarchy", "a conditioned top's template has one meta-learner and one leaf")
    return leaves[0].env.id


def family(cfg: TransferConfig) -> TaskFamily:
    """The task family of a transfer config (from its template leaf's env id)."""
    return family_of(leaf_env_id(cfg.run))


def known_members(env_id: str = "CartPoleFamily-v0") -> dict[str, dict[str, Any]]:
    """Every named member of ``env_id``'s family (CartPole: the physics variants, the easy case,
    and the hard family's members)."""
    return family_of(env_id).named()


def resolve(member: Member, env_id: str = "CartPoleFamily-v0") -> dict[str, Any]:
    """The env kwargs of a member of ``env_id``'s family given by name or as kwargs."""
    if isinstance(member, Mapping):
        return dict(member)
    named = known_members(env_id)
    if member not in named:
        raise ConfigError("members", f"unknown member {member!r}; known: {', '.join(named)}")
    return dict(named[member])


def task_config(run: RunConfig, kwargs: Mapping[str, Any], seed: int) -> RunConfig:
    """The template with its leaf on task ``kwargs`` and run seed ``seed``."""
    data = run.model_dump()
    leaves = [n for n in data["hierarchy"]["nodes"] if n["env"] is not None]
    if len(leaves) != 1 or len(data["hierarchy"]["nodes"]) != 2:
        raise ConfigError("run.hierarchy", "a conditioned top's template has one meta-learner and one leaf")
    leaves[0]["env"]["kwargs"] = dict(kwargs)
    data["seed"] = seed
    return RunConfig.model_validate(data)


def task_envs(
    cfg: TransferConfig, tasks: Sequence[Mapping[str, Any]], seed: int, backend: Backend
) -> OuterVecEnv:
    """One outer env per task (leaves built with ``seed``), all scored in one backend call."""
    envs: list[OuterEnv] = []
    for kwargs in tasks:
        with warnings.catch_warnings():  # its own meta-learner (unused) may warn about batch sizes
            warnings.simplefilter("ignore", UserWarning)
            system = build_system(task_config(cfg.run, kwargs, seed), backend)
        envs.append(system.outer_envs[roots(system.graph)[0]])
    return OuterVecEnv(envs)


def conditioned_env(
    cfg: TransferConfig, tasks: Sequence[Mapping[str, Any]], seed: int, backend: Backend
) -> ContextVecEnv | OuterVecEnv:
    """The env the top trains or acts on: per-task outer envs seen through their contexts."""
    venv = task_envs(cfg, tasks, seed, backend)
    if cfg.context == "zeros":
        return venv
    env_id = family(cfg).env_id
    return ContextVecEnv(venv, tasks, cfg.context, env_id=env_id, probe_steps=cfg.probe_steps)


def build_top(cfg: TransferConfig, env: ContextVecEnv | OuterVecEnv, seed: int) -> BaseAlgorithm:
    """The top's SB3 model (the template's meta-learner settings) on ``env``.

    The PPO minibatch is the whole rollout (``n_steps`` x the number of tasks): with one task that is
    the two-tier best config's ``batch_size`` = ``n_steps``, and every task's step is in each update.
    """
    meta = next(n for n in cfg.run.hierarchy.nodes if n.env is None)
    learner = meta.learner
    if learner.algo == "ppo":
        n_steps = int(learner.kwargs.get("n_steps", 2048))
        kwargs = {**learner.kwargs, "batch_size": n_steps * env.num_envs}
        learner = learner.model_copy(update={"kwargs": kwargs})
    return build_model(learner, env, derived_seed(seed, "model", "top"), path="run.hierarchy.nodes.meta")


def leaf_of(venv: ContextVecEnv | OuterVecEnv, i: int = 0) -> LeafChild:
    """The leaf of task i."""
    outer = venv.venv if isinstance(venv, ContextVecEnv) else venv
    assert isinstance(outer, OuterVecEnv)
    child = outer.envs[i].children[0]
    assert isinstance(child, LeafChild)
    return child


def seed_leaves(
    config: str | Path, seeds: Sequence[int], backend: Backend, fraction: float | None = None
) -> list[LeafChild]:
    """The leaf of a two-tier config built with each seed, its edge's subset ``fraction`` overridden."""
    data = load_config(config).model_dump()
    if fraction is not None:
        data["hierarchy"]["edges"][0]["strategy"]["fraction"] = fraction
    cfg = TransferConfig(run=RunConfig.model_validate(data), context="zeros", members=[{}])
    return [leaf_of(task_envs(cfg, [{}], seed, backend)) for seed in seeds]


def weights_for(venv: ContextVecEnv | OuterVecEnv, action: np.ndarray, i: int = 0) -> np.ndarray:
    """Task i's full leaf weight vector generated by ``action`` (absolute mode: nothing else counts)."""
    outer = venv.venv if isinstance(venv, ContextVecEnv) else venv
    assert isinstance(outer, OuterVecEnv)
    return leaf_of(venv, i).agent(outer.envs[i].weights_for(action))


def score(
    backend: Backend, leaf: LeafChild, weights: np.ndarray, seeds: Sequence[int] | np.ndarray
) -> tuple[float, int]:
    """Mean return and steps of the agent ``weights`` on ``leaf``'s task over episodes ``seeds``."""
    job = EvalJob(leaf.env, leaf.spec, weights, tuple(int(s) for s in seeds), leaf.node)
    result = backend.evaluate([job])[0]
    return result.mean, result.steps


__all__ = [
    "TransferConfig",
    "build_top",
    "conditioned_env",
    "family",
    "generate_zero_shot",
    "known_members",
    "leaf_env_id",
    "leaf_of",
    "load_transfer",
    "resolve",
    "run_config",
    "score",
    "seed_leaves",
    "task_config",
    "task_context",
    "task_envs",
    "transfer_view",
    "weights_for",
]
