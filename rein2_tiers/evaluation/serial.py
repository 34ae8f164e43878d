"""The reference backend: one ``gymnasium.make`` env, one episode and one step at a time."""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np

from rein2_tiers.evaluation.base import EvalJob, EvalResult, check_actions, env_key


class SerialBackend:
    """Plain loops, no batching: slow, obviously correct, the yardstick for the others."""

    def __init__(self) -> None:
        self._envs: dict[tuple[str, str], gym.Env] = {}

    def _env(self, job: EvalJob) -> gym.Env:
        key = env_key(job.env)
        if key not in self._envs:
            self._envs[key] = gym.make(job.env.id, **job.env.kwargs)
        return self._envs[key]

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        return [self._run(job) for job in jobs]

    def _run(self, job: EvalJob) -> EvalResult:
        env = self._env(job)
        params = job.spec.unpack(job.weights)
        returns = np.zeros(len(job.seeds))
        steps = 0
        for i, seed in enumerate(job.seeds):
            obs, _ = env.reset(seed=int(seed))
            done = False
            while not done:
                action = check_actions(job.spec.forward(params, obs[None])[0], job.name)
                obs, reward, terminated, truncated, _ = env.step(action)
                returns[i] += float(reward)
                steps += 1
                done = terminated or truncated
        return EvalResult(returns, steps)

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        self._envs.clear()
