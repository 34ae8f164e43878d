"""n seeded inner-env episodes stepped together: the unit of work of every evaluation backend.

:class:`EpisodeBatch` implementations run n episodes side by side; finished ones drop out
(no autoreset); episode ``i`` starts exactly like ``gymnasium.make(env_id).reset(seed=seeds[i])``.
CartPole, Acrobot and MountainCar (also their families, ``CartPoleFamily-v0``, ``AcrobotFamily-v0``
and ``MountainCarFamily-v0``) have numpy implementations over :mod:`rein2_tiers.inner.physics` (and
:mod:`~rein2_tiers.inner.acrobot_physics`); any other env id falls back to a list of gymnasium
envs (:class:`GymEpisodeBatch`).
"""

import math
from collections.abc import Sequence
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from rein2_tiers.inner.acrobot_family import ACROBOT_FAMILY_ID, ACROBOT_TRANSFORM_NAMES, check_acrobot_signs
from rein2_tiers.inner.acrobot_physics import ACROBOT_PARAM_NAMES, AcrobotParams, acrobot_dynamics
from rein2_tiers.inner.batch_base import (
    EpisodeBatch,
    NativeEpisodeBatch,
    check_can_step,
    check_num_envs,
    check_seeds,
    resolve_max_episode_steps,
    split_reset_bounds,
)
from rein2_tiers.inner.family import CARTPOLE_FAMILY_ID, TRANSFORM_NAMES, check_signs
from rein2_tiers.inner.mountaincar_family import (
    MOUNTAINCAR_FAMILY_ID,
    MOUNTAINCAR_TRANSFORM_NAMES,
    check_mountaincar_signs,
)
from rein2_tiers.inner.physics import (
    CARTPOLE_PARAM_NAMES,
    MOUNTAINCAR_PARAM_NAMES,
    BoolArray,
    CartPoleParams,
    Float32Array,
    Float64Array,
    IntArray,
    MountainCarInPlace,
    MountainCarParams,
    StateArray,
    cartpole_dynamics,
    mountain_car_dynamics,
)


class CartPoleEpisodeBatch(NativeEpisodeBatch):
    """Batched ``CartPole-v1`` episodes."""

    supported_kwargs = frozenset({"max_episode_steps", "sutton_barto_reward"})

    def __init__(
        self,
        num_envs: int,
        *,
        max_episode_steps: int | None = None,
        sutton_barto_reward: bool = False,
    ) -> None:
        super().__init__(
            cartpole_dynamics(sutton_barto_reward=sutton_barto_reward),
            "CartPole-v1",
            num_envs,
            max_episode_steps,
        )


class CartPoleFamilyEpisodeBatch(NativeEpisodeBatch):
    """Batched ``CartPoleFamily-v0`` episodes: CartPole-v1 with its physics and signs as keywords."""

    supported_kwargs = frozenset(
        {"max_episode_steps", "sutton_barto_reward", *CARTPOLE_PARAM_NAMES, *TRANSFORM_NAMES}
    )

    def __init__(
        self,
        num_envs: int,
        *,
        max_episode_steps: int | None = None,
        sutton_barto_reward: bool = False,
        force_sign: int = 1,
        obs_signs: Sequence[int] = (1, 1, 1, 1),
        **physics: float,
    ) -> None:
        # CartPoleParams rejects unknown names (TypeError) and bad values as the env does.
        params = CartPoleParams(**physics)
        self.force_sign, self.obs_signs = check_signs(force_sign, obs_signs)
        super().__init__(
            cartpole_dynamics(
                sutton_barto_reward=sutton_barto_reward,
                params=params,
                force_sign=self.force_sign,
                obs_signs=self.obs_signs,
            ),
            CARTPOLE_FAMILY_ID,
            num_envs,
            max_episode_steps,
        )
        self.params = params


class AcrobotEpisodeBatch(NativeEpisodeBatch):
    """Batched ``Acrobot-v1`` episodes."""

    def __init__(self, num_envs: int, *, max_episode_steps: int | None = None) -> None:
        super().__init__(acrobot_dynamics(), "Acrobot-v1", num_envs, max_episode_steps)


class AcrobotFamilyEpisodeBatch(NativeEpisodeBatch):
    """Batched ``AcrobotFamily-v0`` episodes: Acrobot-v1 with its physics and signs as keywords."""

    supported_kwargs = frozenset({"max_episode_steps", *ACROBOT_PARAM_NAMES, *ACROBOT_TRANSFORM_NAMES})

    def __init__(
        self,
        num_envs: int,
        *,
        max_episode_steps: int | None = None,
        torque_sign: int = 1,
        obs_signs: Sequence[int] = (1, 1, 1, 1, 1, 1),
        **physics: float,
    ) -> None:
        params = AcrobotParams(**physics)  # rejects unknown names (TypeError) and bad values as the env does
        self.torque_sign, self.obs_signs = check_acrobot_signs(torque_sign, obs_signs)
        dynamics = acrobot_dynamics(params=params, torque_sign=self.torque_sign, obs_signs=self.obs_signs)
        super().__init__(dynamics, ACROBOT_FAMILY_ID, num_envs, max_episode_steps)
        self.params = params


class MountainCarEpisodeBatch(NativeEpisodeBatch):
    """Batched ``MountainCar-v0`` episodes."""

    supported_kwargs = frozenset({"max_episode_steps", "goal_velocity"})

    def __init__(
        self, num_envs: int, *, max_episode_steps: int | None = None, goal_velocity: float = 0
    ) -> None:
        super().__init__(
            mountain_car_dynamics(goal_velocity=goal_velocity),
            "MountainCar-v0",
            num_envs,
            max_episode_steps,
        )
        self._in_place = MountainCarInPlace(self.num_envs, goal_velocity=goal_velocity)

    def _advance(self, state: StateArray, actions: IntArray) -> tuple[StateArray, Float64Array, BoolArray]:
        """In place (the batch owns its state): bit-identical to ``mountain_car_step``, fewer temporaries."""
        reward, terminated = self._in_place.step(state, actions)
        return state, reward, terminated


class MountainCarFamilyEpisodeBatch(MountainCarEpisodeBatch):
    """Batched ``MountainCarFamily-v0`` episodes: MountainCar-v0 with its physics and signs as keywords."""

    supported_kwargs = frozenset(
        {"max_episode_steps", *MOUNTAINCAR_PARAM_NAMES, *MOUNTAINCAR_TRANSFORM_NAMES}
    )

    def __init__(
        self,
        num_envs: int,
        *,
        max_episode_steps: int | None = None,
        action_sign: int = 1,
        obs_signs: Sequence[int] = (1, 1),
        **physics: float,
    ) -> None:
        params = MountainCarParams(**physics)  # unknown names (TypeError) and bad values, as the env
        self.action_sign, self.obs_signs = check_mountaincar_signs(action_sign, obs_signs)
        dynamics = mountain_car_dynamics(
            params=params, action_sign=self.action_sign, obs_signs=self.obs_signs
        )
        NativeEpisodeBatch.__init__(self, dynamics, MOUNTAINCAR_FAMILY_ID, num_envs, max_episode_steps)
        self._in_place = MountainCarInPlace(self.num_envs, params=params, action_sign=self.action_sign)
        self.params = params


class GymEpisodeBatch:
    """:class:`EpisodeBatch` over n ``gymnasium.make`` envs, for anything without a native batch.

    Observations are flattened to ``(n, obs_dim)`` float32 so callers see one
    shape contract whichever implementation they get.
    """

    def __init__(self, env_id: str, env_kwargs: dict[str, Any], num_envs: int) -> None:
        self.num_envs = check_num_envs(num_envs)
        env_kwargs, bounds = split_reset_bounds(env_kwargs)
        self._options = None if bounds is None else {"low": bounds[0], "high": bounds[1]}
        self._envs = [gym.make(env_id, **env_kwargs) for _ in range(self.num_envs)]
        self.active: IntArray = np.empty(0, dtype=np.int64)
        self.observation_space = self._envs[0].observation_space
        self.action_space = self._envs[0].action_space
        self._obs_dim = math.prod(self.observation_space.shape or ())
        self._discrete = isinstance(self.action_space, spaces.Discrete)

    def reset(self, seeds: Sequence[int]) -> Float32Array:
        """Reset env i with ``seeds[i]``."""
        seeds = check_seeds(seeds, self.num_envs)
        pairs = zip(self._envs, seeds, strict=True)
        observations = [env.reset(seed=seed, options=self._options)[0] for env, seed in pairs]
        self.active = np.arange(self.num_envs, dtype=np.int64)
        return self._stack(observations)

    def step(self, actions: npt.ArrayLike) -> tuple[Float32Array, Float64Array, BoolArray]:
        """Step the active envs one by one and drop those that ended."""
        actions = np.asarray(actions)
        check_can_step(self.active, actions)
        results = [
            self._envs[i].step(action.item() if self._discrete else action)
            for i, action in zip(self.active, actions, strict=True)
        ]
        rewards = np.array([result[1] for result in results], dtype=np.float64)
        done = np.array([result[2] or result[3] for result in results], dtype=np.bool_)
        self.active = self.active[~done]
        return self._stack([r[0] for r, d in zip(results, done, strict=True) if not d]), rewards, done

    def close(self) -> None:
        """Close every env (renderers, subprocesses, ...)."""
        for env in self._envs:
            env.close()

    def _stack(self, observations: list[Any]) -> Float32Array:
        """``(len, obs_dim)`` float32, also when no episode is left."""
        return np.asarray(observations, dtype=np.float32).reshape(len(observations), self._obs_dim)


class NativeBatchClass(Protocol):
    """A :class:`NativeEpisodeBatch` subclass, built from ``num_envs`` and its ``supported_kwargs``.

    Not ``type[NativeEpisodeBatch]``: the base constructor also takes the dynamics and env id.
    Every subclass accepts ``max_episode_steps``; the other keywords are per env.
    """

    @property
    def supported_kwargs(self) -> frozenset[str]: ...

    def __call__(self, num_envs: int, *, max_episode_steps: int | None = None) -> NativeEpisodeBatch: ...


NATIVE_BATCHES: dict[str, NativeBatchClass] = {
    "CartPole-v1": CartPoleEpisodeBatch,
    CARTPOLE_FAMILY_ID: CartPoleFamilyEpisodeBatch,
    "Acrobot-v1": AcrobotEpisodeBatch,
    ACROBOT_FAMILY_ID: AcrobotFamilyEpisodeBatch,
    "MountainCar-v0": MountainCarEpisodeBatch,
    MOUNTAINCAR_FAMILY_ID: MountainCarFamilyEpisodeBatch,
}


LOWEST_REWARD: dict[str, float] = {
    "MountainCar-v0": -1.0,
    MOUNTAINCAR_FAMILY_ID: -1.0,
    "Acrobot-v1": -1.0,
    ACROBOT_FAMILY_ID: -1.0,
}
"""Envs whose every step's reward is at least this (so a return is at least this x the step limit)."""


def lowest_return(env_id: str, env_kwargs: dict[str, Any]) -> float:
    """The lowest return an episode of ``env_id`` can have; -inf when unknown or unbounded."""
    reward = LOWEST_REWARD.get(env_id)
    if reward is None:
        return -math.inf
    limit = resolve_max_episode_steps(env_id, env_kwargs.get("max_episode_steps"))
    return -math.inf if limit is None else reward * limit


def has_native_batch(env_id: str) -> bool:
    """Whether ``env_id`` has a numpy implementation (for some kwargs)."""
    return env_id in NATIVE_BATCHES


def make_episode_batch(env_id: str, env_kwargs: dict[str, Any], num_envs: int) -> EpisodeBatch:
    """The native batch when it supports ``env_kwargs``, else :class:`GymEpisodeBatch`.

    ``env_kwargs`` may hold :data:`~rein2_tiers.inner.batch_base.RESET_BOUNDS` (screening episodes'
    starts), which either batch applies itself instead of passing it to ``gymnasium.make``.

    ``render_mode=None`` is ignored for the choice since it does not change the
    dynamics; any other render mode needs the real envs.
    """
    native = NATIVE_BATCHES.get(env_id)
    kwargs, bounds = split_reset_bounds(env_kwargs)
    kwargs = {k: v for k, v in kwargs.items() if not (k == "render_mode" and v is None)}
    if native is not None and kwargs.keys() <= native.supported_kwargs:
        batch = native(num_envs, **kwargs)
        batch.reset_bounds = bounds
        return batch
    return GymEpisodeBatch(env_id, env_kwargs, num_envs)
