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
from torch import nn

from rein2_tiers import registry
from rein2_tiers.config.schema import LearnerConfig
from rein2_tiers.errors import ConfigError, one_line
from rein2_tiers.learners.forward import Activation, Head, MLPSpec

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

    def training_state(self) -> dict[str, int]:
        """The counters a checkpoint keeps beside the model's zip (SB3 saves no ``num_timesteps``
        into ``set_parameters``)."""
        return {"num_timesteps": self.model.num_timesteps, "n_updates": getattr(self.model, "_n_updates", 0)}

    def restore(self, zip_path: str, state: dict[str, int]) -> None:
        """Load a checkpoint written by ``model.save`` plus :meth:`training_state`, in place.

        The only place that sets SB3's private ``_n_updates`` (the ``train/n_updates`` log key
        would restart at 0 otherwise); the adapter is the one module that knows SB3's internals.
        """
        self.model.set_parameters(zip_path, exact_match=True)
        self.model.num_timesteps = int(state["num_timesteps"])
        if hasattr(self.model, "_n_updates"):
            self.model._n_updates = int(state["n_updates"])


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
