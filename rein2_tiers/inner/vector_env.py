"""Gymnasium ``VectorEnv`` s for Acrobot-v1 and MountainCar-v0 (gymnasium 1.4 has only CartPole's).

Not used by evaluation (which steps :mod:`rein2_tiers.inner.batch`); they exist for users who
want a fast vector env with gymnasium's ``CartPoleVectorEnv`` conventions, and for the
throughput benchmark.
"""

from typing import Any

import numpy as np
from gymnasium.envs.classic_control.utils import maybe_parse_reset_bounds
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from rein2_tiers.inner.acrobot_physics import acrobot_dynamics
from rein2_tiers.inner.batch import check_num_envs
from rein2_tiers.inner.physics import (
    BoolArray,
    Dynamics,
    Float32Array,
    Float64Array,
    IntArray,
    StateArray,
    mountain_car_dynamics,
)


class _ClassicControlVectorEnv(VectorEnv[Float32Array, IntArray, np.ndarray]):
    """``VectorEnv`` over a :class:`Dynamics`, following ``CartPoleVectorEnv``.

    Same conventions: one generator (seeded by ``reset``) draws the initial
    states of all envs as one ``(state_dim, num_envs)`` sample and, at
    autoreset, one ``(state_dim, k)`` sample for the k envs that ended on the
    previous step (next-step autoreset, with reward 0 and both flags False);
    ``state`` is public with the same layout. Rewards are float64, like
    ``SyncVectorEnv``.
    """

    # Not a ClassVar (RUF012's advice): gymnasium's ``VectorEnv`` declares ``metadata`` as an instance
    # variable, which mypy will not let a ClassVar override. It stays on the class, as in
    # gymnasium's own envs, so it can be read without an instance.
    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}  # noqa: RUF012

    def __init__(self, dynamics: Dynamics, num_envs: int, max_episode_steps: int) -> None:
        self.num_envs = check_num_envs(num_envs)
        self.max_episode_steps = max_episode_steps
        self.single_observation_space = dynamics.observation_space
        self.single_action_space = dynamics.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._dynamics = dynamics
        self._low, self._high = dynamics.reset_bounds
        self.state: StateArray | None = None
        self._steps = np.zeros(self.num_envs, dtype=np.int32)
        self._prev_done = np.zeros(self.num_envs, dtype=np.bool_)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Float32Array, dict[str, Any]]:
        """Seed the generator and draw all initial states; ``options`` may set low/high."""
        super().reset(seed=seed)
        self._low, self._high = maybe_parse_reset_bounds(options, *self._dynamics.reset_bounds)
        self.state = self._dynamics.sample_state(self.np_random, self.num_envs, self._low, self._high)
        self._steps = np.zeros(self.num_envs, dtype=np.int32)
        self._prev_done = np.zeros(self.num_envs, dtype=np.bool_)
        return self._dynamics.observe(self.state), {}

    def step(
        self, actions: IntArray
    ) -> tuple[Float32Array, Float64Array, BoolArray, BoolArray, dict[str, Any]]:
        """Step all envs; those done on the previous step are reset instead."""
        assert self.action_space.contains(actions), f"{actions!r} ({type(actions)}) invalid"
        assert self.state is not None, "Call reset before using step method."
        state, reward, terminated = self._dynamics.step(self.state, np.asarray(actions))
        self._steps += 1
        truncated = self._steps >= self.max_episode_steps
        obs = self._dynamics.observe(state)
        if (reset := self._prev_done).any():
            fresh = self._dynamics.sample_state(self.np_random, int(reset.sum()), self._low, self._high)
            state[:, reset] = fresh
            obs[reset] = self._dynamics.observe(fresh)
            self._steps[reset] = 0
            reward[reset] = 0.0
            terminated[reset] = False
            truncated[reset] = False
        self.state = state
        self._prev_done = terminated | truncated
        return obs, reward, terminated, truncated, {}


class AcrobotVectorEnv(_ClassicControlVectorEnv):
    """Vectorised ``Acrobot-v1``, bit-identical to the single env per episode."""

    def __init__(self, num_envs: int = 1, max_episode_steps: int = 500) -> None:
        super().__init__(acrobot_dynamics(), num_envs, max_episode_steps)


class MountainCarVectorEnv(_ClassicControlVectorEnv):
    """Vectorised ``MountainCar-v0``, bit-identical to the single env per episode."""

    def __init__(self, num_envs: int = 1, max_episode_steps: int = 200, goal_velocity: float = 0) -> None:
        super().__init__(mountain_car_dynamics(goal_velocity=goal_velocity), num_envs, max_episode_steps)
