"""The race's referee: greedy episodes, 10-episode checkpoints, 100-episode confirmations (``race.py``).

One harness for every contestant: the solve thresholds, the three disjoint episode-seed ranges, the
batched greedy episode runner, the :class:`Referee` that scores a policy and raises :class:`Solved`
at a confirmed solver, its SB3 callback, and the numpy forward pass of the Q-nets CMA-ES and REIN-2
write. Imported through ``benchmarks/race.py`` (which sets the one-thread limits first).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

THRESHOLD = {"CartPole-v1": 475.0, "Acrobot-v1": -100.0, "MountainCar-v0": -110.0}
EVAL_EPISODES = 10
CONFIRM_EPISODES = 100
# Disjoint episode-seed ranges (training envs use the small run seeds themselves).
FITNESS_SEEDS = (2**20, 2**30)
EVAL_SEEDS = (2**30, 2**30 + 2**29)
CONFIRM_SEEDS = (2**30 + 2**29, 2**31 - 1)


class Solved(Exception):
    """Raised from inside a learner's loop when the referee confirms a solver."""


class EpisodeRunner(Protocol):
    """What a :class:`Referee` scores policies with: :class:`Episodes`, or a member runner."""

    def run(
        self, act: Callable[[np.ndarray], np.ndarray], seeds: Sequence[int] | np.ndarray
    ) -> tuple[np.ndarray, int]: ...


class Episodes:
    """Greedy episodes of a batched policy ``act(obs[k, d]) -> actions[k]``, one env per episode."""

    def __init__(self, env_id: str) -> None:
        self.env_id = env_id
        self.envs: list[gym.Env] = []

    def run(
        self, act: Callable[[np.ndarray], np.ndarray], seeds: Sequence[int] | np.ndarray
    ) -> tuple[np.ndarray, int]:
        while len(self.envs) < len(seeds):
            self.envs.append(gym.make(self.env_id))
        envs = self.envs[: len(seeds)]
        obs = np.stack([env.reset(seed=int(s))[0] for env, s in zip(envs, seeds, strict=True)])
        returns = np.zeros(len(seeds))
        active = np.ones(len(seeds), dtype=bool)
        steps = 0
        while active.any():
            idx = np.flatnonzero(active)
            actions = np.asarray(act(obs[idx])).reshape(-1)
            for i, a in zip(idx, actions, strict=True):
                o, r, terminated, truncated, _ = envs[i].step(int(a))
                obs[i] = o
                returns[i] += float(r)
                steps += 1
                if terminated or truncated:
                    active[i] = False
        return returns, steps


class Referee:
    """Checkpoint evaluations (10 episodes) and confirmations (100 episodes) on fresh seeds."""

    def __init__(self, env_id: str, seed: int, every: int, log: str = "") -> None:
        self.log = log  # a prefix for progress lines on stderr, or "" for none
        self.threshold = THRESHOLD[env_id]
        self.episodes: EpisodeRunner = Episodes(env_id)
        self.every, self.next = every, every
        self.eval_rng = np.random.default_rng([seed, 1])
        self.confirm_rng = np.random.default_rng([seed, 2])
        self.curve: list[tuple[int, float]] = []
        self.confirmations: list[dict[str, float]] = []
        self.first_hit: int | None = None
        self.confirmed: int | None = None
        self.extra: dict[str, Any] = {}
        # The referee's own episode steps, charged to no one but reported beside every algorithm's:
        # its 10-episode checkpoints and its 100-episode confirmations, up to the confirmed solver.
        self.checkpoint_steps = 0
        self.confirmation_steps = 0

    def due(self, steps: int) -> bool:
        return steps >= self.next

    def check(self, steps: int, act: Callable[[np.ndarray], np.ndarray]) -> None:
        while self.next <= steps:
            self.next += self.every
        seeds = self.eval_rng.integers(*EVAL_SEEDS, size=EVAL_EPISODES)
        returns, used = self.episodes.run(act, seeds)
        self.checkpoint_steps += used
        score = float(returns.mean())
        self.curve.append((steps, score))
        if self.log:
            print(f"  {self.log} {steps} steps: 10-episode mean {score:.1f}", file=sys.stderr, flush=True)
        if score >= self.threshold:
            self.confirm(steps, act, score)

    def confirm(self, steps: int, act: Callable[[np.ndarray], np.ndarray], score: float) -> None:
        """A policy whose 10-episode mean reached the threshold: 100 fresh episodes; Solved if it holds."""
        if self.first_hit is None:
            self.first_hit = steps
        seeds = self.confirm_rng.integers(*CONFIRM_SEEDS, size=CONFIRM_EPISODES)
        returns, used = self.episodes.run(act, seeds)
        self.confirmation_steps += used
        score100 = float(returns.mean())
        self.confirmations.append({"env_steps": steps, "score_10": score, "score_100": score100})
        if self.log:
            print(f"  {self.log} {steps} steps: 100-episode mean {score100:.1f}", file=sys.stderr, flush=True)
        if score100 >= self.threshold:
            self.confirmed = steps
            raise Solved


class RefereeCallback(BaseCallback):
    def __init__(self, referee: Referee, act: Callable[[np.ndarray], np.ndarray]) -> None:
        super().__init__()
        self.referee, self.act = referee, act

    def _on_step(self) -> bool:
        if self.referee.due(self.num_timesteps):
            self.referee.check(self.num_timesteps, self.act)
        return True


class NumpyQNet:
    """Greedy argmax forward pass of an SB3 DQN q_net (Linear/ReLU stack) from a flat weight vector."""

    def __init__(self, shapes: list[tuple[int, ...]]) -> None:
        self.shapes = shapes

    def layers(self, flat: np.ndarray) -> list[np.ndarray]:
        out, i = [], 0
        for shape in self.shapes:
            n = math.prod(shape)
            out.append(flat[i : i + n].reshape(shape))
            i += n
        return out

    def policy(self, flat: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
        params = self.layers(np.asarray(flat, dtype=np.float64))
        pairs = list(zip(params[0::2], params[1::2], strict=True))

        def act(obs: np.ndarray) -> np.ndarray:
            h = np.asarray(obs, dtype=np.float64)
            for j, (w, b) in enumerate(pairs):
                h = h @ w.T + b
                if j < len(pairs) - 1:
                    h = np.maximum(h, 0.0)
            return h.argmax(axis=1)

        return act
