"""The episode-batch protocol and its native base: n seeded episodes over one :class:`Dynamics`.

:class:`EpisodeBatch` is what every evaluation backend steps; :class:`NativeEpisodeBatch` runs it
over a numpy :class:`~rein2_tiers.inner.physics.Dynamics` (its per-env subclasses, and the choice
between them and gymnasium's own envs, are in :mod:`rein2_tiers.inner.batch`).
"""

import operator
from collections.abc import Sequence
from typing import Any, ClassVar, Protocol, runtime_checkable

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium.utils import seeding

from rein2_tiers.inner.physics import BoolArray, Dynamics, Float32Array, Float64Array, IntArray, StateArray


@runtime_checkable
class EpisodeBatch(Protocol):
    """n seeded episodes stepped together; finished ones drop out (no autoreset).

    Attributes:
        num_envs: n, fixed at construction.
        active: Ascending int64 indices (into ``0..n-1``) of running episodes.
        observation_space: The single-env observation space.
        action_space: The single-env action space.
    """

    num_envs: int
    active: IntArray

    # Read-only, so implementations may narrow them (e.g. to ``spaces.Discrete``).
    @property
    def observation_space(self) -> gym.Space[Any]: ...

    @property
    def action_space(self) -> gym.Space[Any]: ...

    def reset(self, seeds: Sequence[int]) -> Float32Array:
        """Start episode i like ``env.reset(seed=seeds[i])``; returns ``(n, obs_dim)``."""
        ...

    def step(self, actions: npt.ArrayLike) -> tuple[Float32Array, Float64Array, BoolArray]:
        """Step every active episode, with actions in ``active`` order.

        Returns:
            Observations of the episodes still active afterwards (new ``active``
            order), and the rewards and done (terminated or truncated) flags of
            all episodes that were stepped (old ``active`` order).
        """
        ...

    def close(self) -> None:
        """Release the episodes' resources."""
        ...


def check_num_envs(num_envs: int) -> int:
    """Reject empty or non-integer batch sizes early, not at the first reset."""
    num_envs = operator.index(num_envs)
    if num_envs < 1:
        raise ValueError(f"num_envs must be positive, got {num_envs}")
    return num_envs


def check_seeds(seeds: Sequence[int], num_envs: int) -> list[int]:
    """Plain ints, because gymnasium's seeding rejects numpy integers."""
    if len(seeds) != num_envs:
        raise ValueError(f"expected {num_envs} seeds, got {len(seeds)}")
    return [operator.index(seed) for seed in seeds]


def check_can_step(active: IntArray, actions: np.ndarray) -> None:
    """Fail loudly rather than silently misalign actions with episodes."""
    if active.size == 0:
        raise RuntimeError("no active episodes: call reset() first")
    if actions.ndim == 0 or len(actions) != active.size:
        raise ValueError(f"expected {active.size} actions (one per active episode), got {actions.shape}")


RESET_BOUNDS = "reset_bounds"
"""A batch keyword, not a ``gymnasium.make`` one: every episode's start is drawn in ``(low, high)``,
as gymnasium's classic-control ``reset(options={"low": low, "high": high})`` draws it."""


def split_reset_bounds(env_kwargs: dict[str, Any]) -> tuple[dict[str, Any], tuple[float, float] | None]:
    """``env_kwargs`` without :data:`RESET_BOUNDS`, and its ``(low, high)`` (None when absent)."""
    kwargs = dict(env_kwargs)
    bounds = kwargs.pop(RESET_BOUNDS, None)
    return kwargs, None if bounds is None else (float(bounds[0]), float(bounds[1]))


def resolve_max_episode_steps(env_id: str, max_episode_steps: int | None) -> int | None:
    """The episode limit ``gymnasium.make`` would apply (``None`` = unlimited)."""
    if max_episode_steps is None:
        return gym.spec(env_id).max_episode_steps
    if max_episode_steps == -1:
        return None
    if not isinstance(max_episode_steps, int) or max_episode_steps <= 0:
        raise ValueError(f"max_episode_steps must be a positive int or -1, got {max_episode_steps!r}")
    return max_episode_steps


class NativeEpisodeBatch:
    """:class:`EpisodeBatch` over a :class:`Dynamics`, with state compacted to the active set.

    All episodes start together, so one step counter serves for truncation.

    Attributes:
        state: ``(state_dim, len(active))`` physics state of the active episodes
            (the single env's ``unwrapped.state``, column per episode).
    """

    supported_kwargs: ClassVar[frozenset[str]] = frozenset({"max_episode_steps"})

    def __init__(self, dynamics: Dynamics, env_id: str, num_envs: int, max_episode_steps: int | None) -> None:
        self.num_envs = check_num_envs(num_envs)
        self.active: IntArray = np.empty(0, dtype=np.int64)
        self.observation_space = dynamics.observation_space
        self.action_space = dynamics.action_space
        self._dynamics = dynamics
        self._max_episode_steps = resolve_max_episode_steps(env_id, max_episode_steps)
        self.state: StateArray = np.empty((0, 0))
        self._elapsed_steps = 0
        self.reset_bounds: tuple[float, float] | None = None
        """``(low, high)`` of the initial-state draw; None: the env's own."""

    def reset(self, seeds: Sequence[int]) -> Float32Array:
        """Each episode gets its own generator, as a single env seeded with its seed."""
        low, high = self.reset_bounds or self._dynamics.reset_bounds
        self.state = np.concatenate(
            [
                self._dynamics.sample_state(seeding.np_random(seed)[0], 1, low, high)
                for seed in check_seeds(seeds, self.num_envs)
            ],
            axis=1,
        )
        self._elapsed_steps = 0
        self.active = np.arange(self.num_envs, dtype=np.int64)
        return self._dynamics.observe(self.state)

    def step(self, actions: npt.ArrayLike) -> tuple[Float32Array, Float64Array, BoolArray]:
        """Advance the active episodes and drop those that ended."""
        actions = self._checked_actions(actions)
        state, reward, done = self._advance(self.state, actions)
        self._elapsed_steps += 1
        if self._max_episode_steps is not None and self._elapsed_steps >= self._max_episode_steps:
            done = np.ones_like(done)
        if np.count_nonzero(done):  # not .any(): this runs once per step of every episode batch
            keep = ~done
            state = state[:, keep]
            self.active = self.active[keep]
        self.state = state
        return self._dynamics.observe(state), reward, done

    def close(self) -> None:
        """Nothing to release; present for the :class:`EpisodeBatch` protocol."""

    def _advance(self, state: StateArray, actions: IntArray) -> tuple[StateArray, Float64Array, BoolArray]:
        """The next state of the active episodes (``Dynamics.step``; subclasses may step in place)."""
        return self._dynamics.step(state, actions)

    def _checked_actions(self, actions: npt.ArrayLike) -> IntArray:
        """Integer actions in the discrete space, as the single envs require."""
        actions = np.asarray(actions)
        check_can_step(self.active, actions)
        if actions.ndim != 1 or actions.dtype.kind not in "iu":
            raise TypeError(f"expected a 1-D integer action array, got {actions.dtype} {actions.shape}")
        # One comparison for both bounds: a negative action is a huge unsigned one.
        if np.count_nonzero(actions.astype(np.int64, copy=False).view(np.uint64) >= self.action_space.n):
            raise ValueError(f"actions must lie in {self.action_space}")
        return actions
