"""One conditioned top over many tasks: sub-env i is child i's outer env, observed through its task.

``ContextVecEnv`` wraps an :class:`~rein2_tiers.envs.outer_vec.OuterVecEnv` whose copy i is the
outer env of one leaf on task i (a linear Q-net, every weight written, absolute: the action names
the agent). Its observation of copy i is task i's context (``inner.context``), so one shared
SB3 policy maps each child's context to that child's weights (per-child actions), and copy i's
reward is child i's score. All copies' agents are still scored in one backend call per step.

A probe context is re-run whenever a copy (re)starts an outer episode, with an episode seed from
this wrapper's own RNG; its steps are added to that copy's next ``info["inner_steps"]`` (and shown
as ``info["probe_steps"]``), so every step the top's observations cost is charged.

The wiring builds one for a meta-learner with a ``context`` (``config.context.ContextConfig``), and
``rein2 train`` trains on it like any outer env; ``info["own_task"]`` marks the copies whose task is
the leaf's own env, the only ones whose agents the leaf's best-agent tracker sees.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

from rein2_tiers.envs.children import LeafChild
from rein2_tiers.envs.outer_vec import OuterVecEnv
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation.base import SEED_HIGH
from rein2_tiers.inner.context import CONTEXT_BOUND, context_size, descriptor, probe, probe_signs
from rein2_tiers.inner.families import family_of


class ContextVecEnv(VecEnvWrapper):
    """``OuterVecEnv`` copies, one per task, each observed as its task's context."""

    def __init__(
        self,
        venv: OuterVecEnv,
        tasks: Sequence[Mapping[str, Any]],
        mode: str,
        *,
        env_id: str = "CartPoleFamily-v0",
        probe_steps: int = 5,
        own: Sequence[bool] | None = None,
    ) -> None:
        if len(tasks) != venv.num_envs:
            raise ValueError(f"{len(tasks)} tasks for {venv.num_envs} outer envs")
        self.own = list(own) if own is not None else [True] * len(tasks)
        """Per copy: its task is the leaf's own env (only those agents go to the best-agent tracker)."""
        size = context_size(mode, env_id)
        space = gym.spaces.Box(-CONTEXT_BOUND, CONTEXT_BOUND, (size,), np.float32)
        super().__init__(venv, observation_space=space)
        self.tasks = [dict(t) for t in tasks]
        self.mode, self.env_id, self.probe_steps = mode, env_id, probe_steps
        self.contexts = np.zeros((self.num_envs, size), np.float32)
        self.pending = np.zeros(self.num_envs, np.int64)  # probe steps not yet charged
        self.rng = np.random.default_rng()
        self.outer = venv
        if mode == "probe_equivariant":
            self._check_equivariant()

    def _check_equivariant(self) -> None:
        """The signs go into the leaf's first layer at each write: the parent must write it whole."""
        if family_of(self.env_id).read_signs is None:
            raise ConfigError("context.mode", f"probe_equivariant: {self.env_id} has no sign reading")
        leaf = self._leaf(0)
        if leaf.subset.mode != "absolute" or leaf.subset.size != leaf.spec.n_weights:
            raise ConfigError(
                "context.mode",
                "probe_equivariant multiplies the leaf's input weights by the task's signs at each write, so "
                "its parent writes every weight in absolute mode (strategy full, outer.action_mode absolute)",
            )

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        self.rng = np.random.default_rng(seed)
        return self.venv.seed(seed)

    def context(self, i: int) -> np.ndarray:
        """Task i's context now (a probe runs and its steps wait to be charged)."""
        if self.mode == "descriptor":
            return descriptor(self.tasks[i], self.env_id)
        seed = int(self.rng.integers(SEED_HIGH))
        if self.mode == "probe_equivariant":
            features, signs, steps = probe_signs(self.env_id, self.tasks[i], seed, self.probe_steps)
            self._leaf(i).input_signs = signs
        else:
            features, steps = probe(self.env_id, self.tasks[i], seed, self.probe_steps)
        self.pending[i] += steps
        return np.sign(features) if self.mode == "probe_sign" else features

    def _leaf(self, i: int) -> LeafChild:
        child = self.outer.envs[i].children[0]
        assert isinstance(child, LeafChild)
        return child

    def get_state(self) -> dict[str, Any]:
        """What a checkpoint needs besides the copies' own states: the probe RNG, contexts, pending steps."""
        state: dict[str, Any] = {
            "rng": self.rng.bit_generator.state,
            "contexts": self.contexts.copy(),
            "pending": self.pending.copy(),
        }
        if self.mode == "probe_equivariant":
            state["signs"] = [self._leaf(i).input_signs for i in range(self.num_envs)]
        return state

    def set_state(self, state: Mapping[str, Any]) -> None:
        self.rng.bit_generator.state = state["rng"]
        self.contexts[:] = state["contexts"]
        self.pending[:] = state["pending"]
        for i, signs in enumerate(state.get("signs", [])):
            self._leaf(i).input_signs = None if signs is None else np.asarray(signs, np.float32)

    def reset(self) -> np.ndarray:
        self.venv.reset()
        for i in range(self.num_envs):
            self.contexts[i] = self.context(i)
        return self.contexts.copy()

    def step_wait(self) -> VecEnvStepReturn:
        _, rewards, dones, infos = self.venv.step_wait()
        for i, info in enumerate(infos):
            info["probe_steps"] = int(self.pending[i])
            info["own_task"] = self.own[i]
            info["inner_steps"] = int(info["inner_steps"]) + int(self.pending[i])
            self.pending[i] = 0
            if dones[i]:
                info["terminal_observation"] = self.contexts[i].copy()
                self.contexts[i] = self.context(i)
        return self.contexts.copy(), rewards, dones, infos


__all__ = ["ContextVecEnv"]
