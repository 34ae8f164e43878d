"""SB3 ``VecEnv`` over n copies of one parent's outer env, all evaluated in one backend call.

With SB3's ``n_envs > 1`` a ``DummyVecEnv`` would step n outer envs one after another, each
evaluating its own generated agents. ``OuterVecEnv.step_wait`` instead writes every copy's
action into its children (``prepare``), evaluates all their leaf jobs with one
``backend.evaluate`` (the vector backend stacks them into one population batch), then
scores each copy (``finish``). Copies follow SB3's conventions: ``seed(s)`` seeds copy i
with ``s + i`` at the next reset, and a finished copy resets itself, leaving its last
observation in ``info["terminal_observation"]``. ``PPO("MlpPolicy", OuterVecEnv(...))``
just works.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvStepReturn

from rein2_tiers.envs.outer import OuterEnv


class OuterVecEnv(VecEnv):
    """n independent copies of one outer env.

    Each copy's step ``info`` is its outer env's (``scores``, ``inner_steps``, ``generated``,
    ``reward``), so an SB3 callback reading ``locals["infos"]`` sees every copy's generated agents;
    ``last_rewards`` and ``last_infos`` keep the latest ones.
    """

    def __init__(self, envs: Sequence[OuterEnv]) -> None:
        if not envs:
            raise ValueError("OuterVecEnv needs at least one outer env")
        self.envs = list(envs)
        first = self.envs[0]
        if any(
            e.observation_space != first.observation_space or e.action_space != first.action_space
            for e in self.envs
        ):
            raise ValueError("all copies must have the same spaces (copies of one outer env)")
        super().__init__(len(self.envs), first.observation_space, first.action_space)
        self.backend = first.backend
        self.last_rewards = np.zeros(self.num_envs, dtype=np.float32)
        self.last_infos: list[dict[str, Any]] = [{} for _ in self.envs]
        self._actions: np.ndarray | None = None

    @classmethod
    def copies(cls, env: OuterEnv, n: int) -> OuterVecEnv:
        """``env`` itself and ``n - 1`` copies of it (so checkpoints of ``env`` cover copy 0)."""
        return cls([env, *(env.copy() for _ in range(n - 1))])

    def reset(self) -> np.ndarray:
        obs = []
        for i, env in enumerate(self.envs):
            options = {"options": self._options[i]} if self._options[i] else {}
            o, self.reset_infos[i] = env.reset(seed=self._seeds[i], **options)
            obs.append(o)
        self._reset_seeds()
        self._reset_options()
        return np.stack(obs)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        assert self._actions is not None, "step_async must come first"
        jobs = [env.prepare(action) for env, action in zip(self.envs, self._actions, strict=True)]
        results = iter(self.backend.evaluate([job for own in jobs for job in own]))
        obs, dones = [], np.zeros(self.num_envs, dtype=bool)
        for i, (env, own) in enumerate(zip(self.envs, jobs, strict=True)):
            o, reward, terminated, truncated, info = env.finish([next(results) for _ in own])
            info["TimeLimit.truncated"] = truncated and not terminated
            dones[i] = terminated or truncated
            if dones[i]:
                info["terminal_observation"] = o
                o, self.reset_infos[i] = env.reset()
            obs.append(o)
            self.last_rewards[i], self.last_infos[i] = reward, info
        self._actions = None
        return np.stack(obs), self.last_rewards.copy(), dones, list(self.last_infos)

    def close(self) -> None:
        """Nothing to release: the backend belongs to whoever built the outer envs."""

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.envs[i], attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        for i in self._get_indices(indices):
            setattr(self.envs[i], attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        return [
            getattr(self.envs[i], method_name)(*method_args, **method_kwargs)
            for i in self._get_indices(indices)
        ]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [isinstance(self.envs[i], wrapper_class) for i in self._get_indices(indices)]
