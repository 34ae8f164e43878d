"""Write a behaviour into a leaf of any seed: the offsets on its own random subset that make it act so.

A seed-general top cannot name weights: in the paper's formulation (relative offsets on a random
subset of a randomly initialised net) the same offsets mean a different agent on every leaf seed.
What carries over between seeds is a behaviour. The writer reads the leaf it writes (the forward pass
and gradients of its initialised network at probe states) and fits the offsets on the leaf's subset,
within the action bound, so that its greedy action follows the linear rule ``theta . s + bias > 0``
on those states. Deterministic: float64 on the CPU, probe states from a fixed generator.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field

from rein2_tiers.envs.children import LeafChild
from rein2_tiers.errors import ConfigError
from rein2_tiers.learners.forward import MLPSpec


class WriterSettings(BaseModel):
    """How the writer fits a behaviour: its probe states, optimiser steps and decision sharpness."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    probe_states: int = Field(default=512, gt=0, le=100_000)
    state_scale: tuple[float, ...] = Field(default=(0.5, 0.5, 0.05, 0.5), min_length=1)
    """The probe states' std per observation dimension (the default: a balancing CartPole's spread)."""
    iterations: int = Field(default=200, gt=0, le=100_000)
    learning_rate: float = Field(default=0.05, gt=0, le=10)
    temperature: float = Field(default=10.0, gt=0, le=1e4)
    """Scales ``Q1 - Q0`` inside the logistic loss: larger asks for a wider margin."""


def probe_states(settings: WriterSettings) -> np.ndarray:
    """The fixed states the writer fits on (the same for every leaf)."""
    scale = np.asarray(settings.state_scale, np.float64)
    return np.random.default_rng(0).standard_normal((settings.probe_states, scale.size)) * scale


def q_values(spec: MLPSpec, weights: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
    """A relu Q-network's outputs at ``states`` for a flat ``weights`` tensor, differentiable in it."""
    x, pos = states, 0
    for n, (i, o) in enumerate(spec.layers):
        x = x @ weights[pos : pos + i * o].reshape(o, i).T + weights[pos + i * o : pos + i * o + o]
        pos += i * o + o
        x = torch.relu(x) if n < len(spec.layers) - 1 else x
    return x


def _check(leaf: LeafChild, theta: Sequence[float], settings: WriterSettings) -> None:
    n_in = leaf.spec.layers[0][0]
    if leaf.spec.head != "argmax" or leaf.spec.n_out != 2:
        raise ConfigError(
            "",
            f"the behaviour writer writes a leaf with two discrete actions; {leaf.node} has "
            + (f"{leaf.spec.n_out}" if leaf.spec.head == "argmax" else f"a {leaf.spec.head} head"),
        )
    if leaf.spec.activation != "relu":
        raise ConfigError(
            "", f"the behaviour writer needs a relu Q-network; {leaf.node} uses {leaf.spec.activation}"
        )
    if leaf.subset.mode != "offset":
        raise ConfigError("", "the behaviour writer writes relative offsets (outer.action_mode: offset)")
    if len(theta) != n_in or len(settings.state_scale) != n_in:
        raise ConfigError(
            "",
            f"the behaviour has {len(theta)} gains and {len(settings.state_scale)} state scales "
            f"for {leaf.node}'s {n_in} observation dimensions",
        )


def write_behaviour(
    leaf: LeafChild, theta: Sequence[float], bias: float, settings: WriterSettings
) -> np.ndarray:
    """The subset action (within the bound) that makes ``leaf`` push right where ``theta . s + bias > 0``."""
    _check(leaf, theta, settings)
    states = torch.as_tensor(probe_states(settings))
    labels = (states @ torch.as_tensor(np.asarray(theta, np.float64)) + bias > 0).double()
    idx = torch.as_tensor(leaf.subset.indices)
    initial = torch.tensor(leaf.weights, dtype=torch.float64)
    initial[idx] = torch.as_tensor(leaf.subset.initial, dtype=torch.float64)
    scale = torch.as_tensor(np.broadcast_to(leaf.subset.scale, idx.shape).astype(np.float64))
    bound = leaf.subset.bound
    action = torch.zeros(idx.numel(), dtype=torch.float64, requires_grad=True)
    optimiser = torch.optim.Adam([action], lr=settings.learning_rate)
    for _ in range(settings.iterations):
        weights = initial.index_put((idx,), initial[idx] + scale * action.clamp(-bound, bound))
        q = q_values(leaf.spec, weights, states)
        loss = torch.nn.functional.binary_cross_entropy_with_logits(
            settings.temperature * (q[:, 1] - q[:, 0]), labels
        )
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    return action.detach().clamp(-bound, bound).numpy().astype(np.float32)


def written_agent(leaf: LeafChild, action: np.ndarray) -> np.ndarray:
    """The leaf's full weight vector with ``action`` (from :func:`write_behaviour`) written as offsets."""
    values = leaf.subset.initial + leaf.subset.scale * np.clip(action, -leaf.subset.bound, leaf.subset.bound)
    return leaf.agent(values.astype(np.float32))


__all__ = ["WriterSettings", "probe_states", "q_values", "write_behaviour", "written_agent"]
