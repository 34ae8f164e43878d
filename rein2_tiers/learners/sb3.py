"""Adapter that exposes an SB3 algorithm's acting network as one flat weight vector.

"Its weights" are the acting path only: DQN's ``q_net`` (never ``q_net_target``, which is
kept a copy), PPO/A2C's ``mlp_extractor.policy_net`` + ``action_net`` (never the value
head), SAC's ``latent_pi`` + ``mu``, TD3/DDPG's ``actor.mu`` (``actor_target`` kept a copy).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.type_aliases import GymEnv
from stable_baselines3.common.utils import LinearSchedule
from torch import nn

from rein2_tiers import registry
from rein2_tiers.config.schema import LearnerConfig
from rein2_tiers.errors import ConfigError, one_line
from rein2_tiers.learners.forward import Activation, Head, MLPSpec
from rein2_tiers.learners.quiet_torch import import_dynamo_quietly
from rein2_tiers.learners.validate import MAX_LEARNING_RATE

import_dynamo_quietly()  # before any optimizer exists: no compile-cache folder in TMPDIR

_ACTIVATIONS: dict[type[nn.Module], Activation] = {
    nn.ReLU: "relu",
    nn.Tanh: "tanh",
    nn.ELU: "elu",
    nn.LeakyReLU: "leaky_relu",
}


def _acting_modules(model: BaseAlgorithm) -> tuple[list[nn.Module], Head, list[nn.Module]]:
    """(modules whose parameters are the weights, head kind, modules kept as copies)."""
    policy: Any = model.policy
    name = type(model).__name__
    if hasattr(policy, "q_net") and hasattr(policy, "q_net_target"):
        return [policy.q_net.q_net], "argmax", [policy.q_net_target.q_net]
    if hasattr(policy, "mlp_extractor") and hasattr(policy, "action_net"):
        head: Head = "argmax" if isinstance(model.action_space, gym.spaces.Discrete) else "clip"
        return [policy.mlp_extractor.policy_net, policy.action_net], head, []
    actor = getattr(policy, "actor", None)
    if actor is not None and hasattr(actor, "latent_pi"):
        return [actor.latent_pi, actor.mu], "tanh", []
    if actor is not None and hasattr(actor, "mu"):
        return [actor.mu], "tanh", [policy.actor_target.mu]
    raise TypeError(f"rein2_tiers cannot find the acting network of a {name} policy")


def _linear_spec(modules: list[nn.Module], head: Head, space: gym.Space) -> MLPSpec:
    layers: list[tuple[int, int]] = []
    activations: set[Activation] = set()
    pending: Activation | None = None
    for module in modules:
        for sub in module.modules() if not isinstance(module, nn.Linear) else [module]:
            if isinstance(sub, nn.Linear):
                if pending is not None:
                    activations.add(pending)
                layers.append((sub.in_features, sub.out_features))
                pending = None
            elif type(sub) in _ACTIVATIONS:
                pending = _ACTIVATIONS[type(sub)]
    # A trailing activation (TD3's final Tanh) is part of the head, not of the MLP.
    if len(activations) > 1:
        raise TypeError(f"mixed activations {sorted(activations)} are not supported")
    low: tuple[float, ...] = ()
    high: tuple[float, ...] = ()
    if isinstance(space, gym.spaces.Box):
        low, high = tuple(space.low.astype(float).ravel()), tuple(space.high.astype(float).ravel())
    return MLPSpec(tuple(layers), activations.pop() if activations else "identity", head, low, high)


class SB3Learner:
    """One node's SB3 algorithm, with its acting weights as a flat float32 vector."""

    def __init__(self, model: BaseAlgorithm) -> None:
        self.model = model
        self._modules, head, self._copies = _acting_modules(model)
        self._params = [p for m in self._modules for p in m.parameters()]
        self.spec = _linear_spec(self._modules, head, model.action_space)
        if self.spec.n_weights != self.n_weights:
            raise TypeError(f"acting network of {type(model).__name__} is not a plain MLP")

    @property
    def n_weights(self) -> int:
        return sum(p.numel() for p in self._params)

    def get_flat(self) -> np.ndarray:
        with torch.no_grad():
            return nn.utils.parameters_to_vector(self._params).cpu().numpy().astype(np.float32)

    def set_flat(self, flat: np.ndarray) -> None:
        flat = np.asarray(flat, dtype=np.float32)
        if flat.shape != (self.n_weights,):
            raise ValueError(f"expected {self.n_weights} weights, got shape {flat.shape}")
        if not np.all(np.isfinite(flat)):
            raise ValueError("weights contain NaN or inf")
        with torch.no_grad():
            device = self._params[0].device
            nn.utils.vector_to_parameters(torch.as_tensor(flat, device=device), self._params)
            for source, copy in zip(self._modules, self._copies, strict=False):
                copy.load_state_dict(source.state_dict())

    def write_subset(self, indices: np.ndarray, values: np.ndarray) -> None:
        flat = self.get_flat()
        flat[indices] = values
        self.set_flat(flat)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Greedy actions for a batch of observations, via the numpy forward pass."""
        return self.spec.act(self.get_flat(), obs)

    def training_state(self) -> dict[str, Any]:
        """What a checkpoint keeps beside the model's zip so ``learn()`` continues where it was.

        SB3's zip holds the policy and its optimizer, not the counters nor the rollout position:
        ``num_timesteps``, ``_n_updates``, the last observation and episode starts (so the next
        ``learn(reset_num_timesteps=False)`` does not reset the env), the episode-info buffers and
        the ``Monitor`` wrappers' running episodes. Plain data (JSON values and numpy arrays).
        Taken at the start of a rollout, when the rollout buffer is empty.
        """
        model: Any = self.model
        last_obs = model._last_obs
        starts = model._last_episode_starts
        return {
            "num_timesteps": int(model.num_timesteps),
            "n_updates": int(getattr(model, "_n_updates", 0)),
            "episode_num": int(model._episode_num),
            "last_obs": None if last_obs is None else np.array(last_obs),
            "last_episode_starts": None if starts is None else np.array(starts, dtype=bool),
            "ep_info": None if model.ep_info_buffer is None else [dict(e) for e in model.ep_info_buffer],
            "ep_success": None
            if model.ep_success_buffer is None
            else [bool(x) for x in model.ep_success_buffer],
            "monitors": [_monitor_state(m) for m in _monitors(model)],
        }

    def restore(self, zip_path: str, state: dict[str, Any]) -> None:
        """Load a checkpoint written by ``model.save`` plus :meth:`training_state`, in place.

        The only place that sets SB3's private attributes (``_n_updates``, ``_last_obs``, ...);
        the adapter is the one module that knows SB3's internals.
        """
        from collections import deque

        model: Any = self.model
        model.set_parameters(zip_path, exact_match=True)
        model.num_timesteps = int(state["num_timesteps"])
        if hasattr(model, "_n_updates"):
            model._n_updates = int(state["n_updates"])
        if "episode_num" not in state:  # an older checkpoint: counters only
            return
        model._episode_num = int(state["episode_num"])
        if state["last_obs"] is not None:
            model._last_obs = np.array(state["last_obs"], dtype=model.observation_space.dtype)
        if state["last_episode_starts"] is not None:
            model._last_episode_starts = np.array(state["last_episode_starts"], dtype=bool)
        window = model._stats_window_size
        if state["ep_info"] is not None:
            model.ep_info_buffer = deque((dict(e) for e in state["ep_info"]), maxlen=window)
        if state["ep_success"] is not None:
            model.ep_success_buffer = deque((bool(x) for x in state["ep_success"]), maxlen=window)
        monitors = _monitors(model)
        if len(monitors) != len(state["monitors"]):
            raise ValueError(f"{len(state['monitors'])} saved Monitor states for {len(monitors)} Monitors")
        for monitor, saved in zip(monitors, state["monitors"], strict=True):
            monitor.needs_reset = bool(saved["needs_reset"])
            monitor.rewards = [float(r) for r in saved["rewards"]]
            monitor.episode_returns = [float(r) for r in saved["episode_returns"]]
            monitor.episode_lengths = [int(n) for n in saved["episode_lengths"]]
            monitor.episode_times = [float(t) for t in saved["episode_times"]]
            monitor.total_steps = int(saved["total_steps"])


def _monitors(model: BaseAlgorithm) -> list[Any]:
    """The ``Monitor`` wrappers SB3 put around the model's envs (a ``DummyVecEnv`` of them)."""
    from stable_baselines3.common.monitor import Monitor

    venv = model.get_env()
    envs = getattr(venv, "envs", None) or []
    return [e for e in envs if isinstance(e, Monitor)]


def _monitor_state(monitor: Any) -> dict[str, Any]:
    return {
        "needs_reset": bool(monitor.needs_reset),
        "rewards": [float(r) for r in monitor.rewards],
        "episode_returns": [float(r) for r in monitor.episode_returns],
        "episode_lengths": [int(n) for n in monitor.episode_lengths],
        "episode_times": [float(t) for t in monitor.episode_times],
        "total_steps": int(monitor.total_steps),
    }


def build_model(
    cfg: LearnerConfig, env: GymEnv, seed: int, *, leaf: bool = False, path: str = "learner"
) -> BaseAlgorithm:
    """Construct the configured SB3 algorithm on ``env`` (no training happens here).

    The settings are checked first (``learners.validate``); whatever the SB3 constructor still
    refuses becomes a ``ConfigError`` at ``path`` (the node's ``learner`` in the YAML). An
    assertion about the action space is left to the caller, which knows which env it is.
    """
    from rein2_tiers.learners.validate import check_learner

    check_learner(cfg, path)
    algo_cls = registry.resolve("algorithm", cfg.algo)
    kwargs = dict(cfg.kwargs)
    policy_kwargs = dict(kwargs.pop("policy_kwargs", {}) or {})
    if cfg.net_arch is not None:
        policy_kwargs["net_arch"] = list(cfg.net_arch)
    if leaf and "buffer_size" in _init_params(algo_cls):
        # Leaves are never trained by gradient: a replay buffer would be dead weight.
        kwargs.setdefault("buffer_size", 1)
        kwargs.setdefault("learning_starts", 0)
    if cfg.learning_rate_times_k is not None:
        kwargs["learning_rate"] = cfg.learning_rate_times_k / _action_dims(env)
        if kwargs["learning_rate"] > MAX_LEARNING_RATE:  # as kwargs.learning_rate
            raise ConfigError(
                f"{path}.learning_rate_times_k",
                f"gives learning_rate {kwargs['learning_rate']:g} for {_action_dims(env)} action "
                f"dimensions; at most {MAX_LEARNING_RATE:g}",
            )
    if cfg.learning_rate_decay_to is not None:  # falls linearly over the run's one learn()
        start = float(kwargs["learning_rate"])
        kwargs["learning_rate"] = LinearSchedule(start, start * cfg.learning_rate_decay_to, 1.0)
    kwargs.setdefault("verbose", 0)
    try:
        return algo_cls(
            cfg.policy, env, seed=seed, policy_kwargs=policy_kwargs or None, device="cpu", **kwargs
        )
    except AssertionError as err:
        if "action space" in str(err):
            raise
        raise ConfigError(path, one_line(f"{algo_cls.__name__} refuses these settings: {err}")) from None
    except (TypeError, ValueError, RuntimeError, KeyError) as err:
        raise ConfigError(path, one_line(f"{algo_cls.__name__} refuses these settings: {err}")) from None


def _action_dims(env: GymEnv) -> int:
    shape = env.action_space.shape
    return int(np.prod(shape)) if shape else 1


def _init_params(cls: type[BaseAlgorithm]) -> set[str]:
    import inspect

    return set(inspect.signature(cls.__init__).parameters)
