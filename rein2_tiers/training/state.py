"""What a checkpoint needs beyond the models: the process-wide RNGs, stop signals, and the
pydantic model of the trainer's ``state.json`` (every field checked on load).

A bit-identical resume restores, besides every object's own state, the three global RNGs
SB3 draws from: torch (action sampling), numpy (minibatch permutations) and Python's
``random``. :class:`StopSignals` turns the first SIGINT / SIGTERM into a request the loop
honours at its next safe point (a checkpoint, then :class:`~rein2_tiers.errors.TrainingInterrupted`).
"""

from __future__ import annotations

import random
import signal
import threading
from types import FrameType, TracebackType
from typing import Any

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field
from torch.optim.optimizer import register_optimizer_step_pre_hook

from rein2_tiers.evaluation import stop as evaluation_stop

# -- global RNGs ----------------------------------------------------------------------------


def global_rng_state() -> dict[str, Any]:
    """torch's, numpy's and Python's global RNG states as plain data (JSON values + arrays)."""
    _, keys, pos, has_gauss, cached = np.random.get_state()
    version, internal, gauss_next = random.getstate()
    return {
        "torch": torch.get_rng_state().numpy().copy(),
        "numpy": {
            "keys": np.array(keys),
            "pos": int(pos),
            "has_gauss": int(has_gauss),
            "cached": float(cached),
        },
        "python": {
            "version": int(version),
            "internal": np.array(internal, np.int64),
            "gauss_next": gauss_next,
        },
    }


def set_global_rng_state(state: dict[str, Any]) -> None:
    """Restore a :func:`global_rng_state` result."""
    torch.set_rng_state(torch.from_numpy(np.asarray(state["torch"], np.uint8).copy()))
    n = state["numpy"]
    np.random.set_state(
        ("MT19937", np.asarray(n["keys"], np.uint32), int(n["pos"]), int(n["has_gauss"]), float(n["cached"]))
    )
    p = state["python"]
    internal = tuple(int(x) for x in np.asarray(p["internal"]))
    random.setstate((int(p["version"]), internal, p["gauss_next"]))


# -- replay buffers (off-policy meta-learners) ----------------------------------------------

REPLAY_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
"""The arrays of SB3's ``ReplayBuffer`` (``next_observations`` is None with ``optimize_memory_usage``)."""


def replay_buffer_state(model: Any) -> dict[str, Any] | None:
    """The filled part of an off-policy model's replay buffer as plain arrays (no pickle), or None.

    SB3's ``save_replay_buffer`` pickles the buffer; a checkpoint holds only arrays, so it is
    read back without unpickling and covered by the checkpoint's manifest like every other file.
    """
    buffer = getattr(model, "replay_buffer", None)
    if buffer is None:
        return None
    size = buffer.buffer_size if buffer.full else buffer.pos
    arrays = {
        name: np.array(getattr(buffer, name)[:size])
        for name in REPLAY_ARRAYS
        if getattr(buffer, name, None) is not None
    }
    return {
        "pos": int(buffer.pos),
        "full": bool(buffer.full),
        "arrays": arrays,
        "variables": _variables(model),
    }


def _variables(model: Any) -> dict[str, np.ndarray]:
    """SB3's "pytorch variables" (SAC's ``log_ent_coef``): in its zip, but ``set_parameters`` skips them."""
    _, names = model._get_torch_save_params()
    out: dict[str, np.ndarray] = {}
    for name in names:
        value = getattr(model, name, None)
        if isinstance(value, torch.Tensor):
            out[name] = value.detach().cpu().numpy().copy()
    return out


def restore_replay_buffer(model: Any, state: dict[str, Any] | None) -> None:
    """Refill ``model.replay_buffer`` from :func:`replay_buffer_state`; ValueError if it does not fit."""
    buffer = getattr(model, "replay_buffer", None)
    if buffer is None or state is None:
        if (buffer is None) != (state is None):
            raise ValueError("replay buffer: the checkpoint and the model disagree on having one")
        return
    pos, full = int(state["pos"]), bool(state["full"])
    size = buffer.buffer_size if full else pos
    if not 0 <= pos <= buffer.buffer_size:
        raise ValueError(f"replay buffer position {pos} is outside its {buffer.buffer_size} slots")
    saved = state["arrays"]
    names = [n for n in REPLAY_ARRAYS if getattr(buffer, n, None) is not None]
    if sorted(saved) != sorted(names):
        raise ValueError(f"replay buffer arrays {sorted(saved)}, not {sorted(names)}")
    for name in names:
        target = getattr(buffer, name)
        value = np.asarray(saved[name])
        if value.shape != (size, *target.shape[1:]):
            raise ValueError(f"replay buffer {name} has shape {value.shape}, not {(size, *target.shape[1:])}")
        target[:size] = value
    buffer.pos, buffer.full = pos, full
    variables = _variables(model)
    saved_vars = state.get("variables", {})
    if sorted(saved_vars) != sorted(variables):
        raise ValueError(f"torch variables {sorted(saved_vars)}, not {sorted(variables)}")
    with torch.no_grad():
        for name, value in saved_vars.items():
            current = getattr(model, name)
            if tuple(np.shape(value)) != tuple(current.shape):
                raise ValueError(f"{name} has shape {np.shape(value)}, not {tuple(current.shape)}")
            current.copy_(torch.as_tensor(np.asarray(value), dtype=current.dtype))


def pending_log_state(logger: Any) -> dict[str, Any]:
    """What an SB3 logger recorded but has not dumped yet (plain numbers and strings only).

    An off-policy model dumps at episode ends, so a checkpoint at a rollout start can fall between
    a ``train/*`` record and its dump; the resumed run must write that row as the whole run did.
    """
    values: dict[str, Any] = {}
    dtypes: dict[str, str] = {}  # a float32 prints shorter than its float64: the row keeps its type
    for key, value in getattr(logger, "name_to_value", {}).items():
        if isinstance(value, bool | int | float | str | np.number):
            values[key] = value.item() if isinstance(value, np.number) else value
            if isinstance(value, np.number):
                dtypes[key] = value.dtype.name
    return {
        "values": values,
        "dtypes": dtypes,
        "counts": {k: int(v) for k, v in getattr(logger, "name_to_count", {}).items() if k in values},
        "excluded": {
            k: list(v) if isinstance(v, tuple | list) else v
            for k, v in getattr(logger, "name_to_excluded", {}).items()
            if k in values
        },
    }


def restore_pending_log(logger: Any, state: dict[str, Any] | None) -> None:
    """Put :func:`pending_log_state` back into a fresh SB3 logger."""
    if not state:
        return
    dtypes = state.get("dtypes", {})  # absent from a checkpoint of an earlier version
    logger.name_to_value.update(
        {k: np.dtype(dtypes[k]).type(v) if k in dtypes else v for k, v in state["values"].items()}
    )
    logger.name_to_count.update(state["counts"])
    for key, excluded in state["excluded"].items():
        logger.name_to_excluded[key] = tuple(excluded) if isinstance(excluded, list) else excluded


# -- stop signals ---------------------------------------------------------------------------


class StopSignals:
    """While active, the first SIGINT or SIGTERM is only noted (``signum``); a second one stops at once.

    An SB3 update that would hold the noted request past ``evaluation.stop.GRACE`` is cut at its next
    optimizer step (a torch step pre-hook, installed while active): the run stops with its last
    checkpoint, which the update never touched.

    Installed only from the main thread (Python delivers signals there); elsewhere it does nothing.
    Re-entrant: ``train()`` holds it for the whole run (from before the run directory exists to
    after the export), and the loop's own ``with`` reuses it (:meth:`active`). A noted request is
    also passed to ``evaluation.stop``, so a long evaluation ends within seconds.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)
    _current: StopSignals | None = None

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict[int, Any] = {}
        self._depth = 0
        self._update_hook: Any = None

    @classmethod
    def active(cls) -> StopSignals:
        """The instance installed now, or a new one."""
        return cls._current if cls._current is not None else cls()

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is not None:  # asked twice: stop now (the last checkpoint is complete)
            self._restore()
            raise KeyboardInterrupt
        self.signum = signum
        evaluation_stop.request(signum)

    def __enter__(self) -> StopSignals:
        self._depth += 1
        if self._depth == 1:
            evaluation_stop.clear()
            self._update_hook = register_optimizer_step_pre_hook(evaluation_stop.check_update)
            if threading.current_thread() is threading.main_thread():
                for sig in self.SIGNALS:
                    self._previous[sig] = signal.signal(sig, self._handle)
                StopSignals._current = self
        return self

    def _restore(self) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        if self._previous:
            StopSignals._current = None
        self._previous = {}

    def __exit__(
        self, kind: type[BaseException] | None, err: BaseException | None, tb: TracebackType | None
    ) -> None:
        self._depth -= 1
        if self._depth == 0:
            self._restore()
            self._update_hook.remove()
            evaluation_stop.clear()


# -- state.json -----------------------------------------------------------------------------


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class ArrayRef(_Strict):
    """``{"__array__": key}``: an array stored in ``arrays.npz``."""

    model_config = ConfigDict(extra="forbid", strict=True, populate_by_name=True)
    key: str = Field(alias="__array__")


class BitGenerator(BaseModel):
    """A numpy ``bit_generator.state`` (PCG64 for gymnasium's and the trackers' generators)."""

    model_config = ConfigDict(extra="allow", strict=True)
    bit_generator: str
    state: dict[str, int]


class MonitorState(_Strict):
    needs_reset: bool
    rewards: list[float]
    episode_returns: list[float]
    episode_lengths: list[int]
    episode_times: list[float]
    total_steps: int = Field(ge=0)


class AgentState(_Strict):
    """One learning node's SB3 counters and rollout position (``SB3Learner.training_state``)."""

    num_timesteps: int = Field(ge=0)
    n_updates: int = Field(ge=0)
    episode_num: int = Field(default=0, ge=0)
    last_obs: ArrayRef | None = None
    last_episode_starts: ArrayRef | None = None
    ep_info: list[dict[str, float]] | None = None
    ep_success: list[bool] | None = None
    monitors: list[MonitorState] = Field(default_factory=list)


class OuterState(_Strict):
    """``OuterEnv.get_state()``."""

    rng: BitGenerator
    t: int = Field(ge=0)
    prev: ArrayRef
    last_action: ArrayRef
    weights: dict[str, ArrayRef]


class ContextState(_Strict):
    """``ContextVecEnv.get_state()``: a conditioned top's probe RNG, its copies' contexts, steps to charge."""

    rng: BitGenerator
    contexts: ArrayRef
    pending: ArrayRef


class FactoryState(_Strict):
    """``FactoryEnv.get_state()`` without its outer envs (saved once, under ``envs``)."""

    agents: list[str]
    obs: dict[str, ArrayRef]
    last_rewards: dict[str, float]
    last_steps: dict[str, int]
    num_steps: int = Field(ge=0)
    episode_steps: int = Field(ge=0)


class LogState(_Strict):
    meta_steps: int = Field(ge=0)
    inner_steps: int = Field(ge=0)
    node_steps: dict[str, int]
    rewards: dict[str, list[float]]
    elapsed: float = Field(ge=0)


class TrackerState(_Strict):
    best_screen: float
    best_score: float
    rechecks: int = Field(ge=0)
    rng: BitGenerator


class NumpyRng(_Strict):
    keys: ArrayRef
    pos: int
    has_gauss: int
    cached: float


class PythonRng(_Strict):
    version: int
    internal: ArrayRef
    gauss_next: float | None


class GlobalRng(_Strict):
    torch: ArrayRef
    numpy: NumpyRng
    python: PythonRng


class ReplayState(_Strict):
    """:func:`replay_buffer_state` of one off-policy agent."""

    pos: int = Field(ge=0)
    full: bool
    arrays: dict[str, ArrayRef]
    variables: dict[str, ArrayRef] = Field(default_factory=dict)


class TrainerState(_Strict):
    """Every field of the trainer's ``state.json`` (arrays are :class:`ArrayRef` into ``arrays.npz``)."""

    fingerprint: str = Field(pattern=r"^[0-9a-f]{64}$")
    config: dict[str, Any] | None = None  # the run's config as dumped (absent in older checkpoints)
    meta_steps: int = Field(ge=0)
    turn: int = Field(default=0, ge=0)
    log: LogState
    agents: dict[str, AgentState]
    envs: dict[str, OuterState]
    vec_envs: dict[str, list[OuterState]] = Field(default_factory=dict)
    contexts: dict[str, ContextState] = Field(default_factory=dict)
    factory: FactoryState | None
    subsets: dict[str, ArrayRef]
    trackers: dict[str, TrackerState]
    best: dict[str, ArrayRef]
    rng: GlobalRng | None = None
    replay: dict[str, ReplayState | None] = Field(default_factory=dict)
    pending_logs: dict[str, dict[str, Any]] = Field(default_factory=dict)
