"""The acting network as plain numpy: a picklable spec plus a flat weight vector.

Evaluation needs only ``obs -> greedy action`` for a given weight vector. Doing it in numpy
on pre-unpacked matrices skips SB3's per-call overhead (and torch), batches freely across
episodes and across agents, and ships to Ray workers as a few arrays.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

Head = Literal["argmax", "clip", "tanh"]
Activation = Literal["relu", "tanh", "identity", "elu", "leaky_relu"]


def _activate(x: np.ndarray, kind: Activation) -> np.ndarray:
    if kind == "relu":
        return np.maximum(x, 0.0, out=x)
    if kind == "tanh":
        return np.tanh(x, out=x)
    if kind == "elu":
        return np.where(x > 0, x, np.expm1(x))
    if kind == "leaky_relu":
        return np.where(x > 0, x, 0.01 * x)
    return x


@dataclass(frozen=True)
class MLPSpec:
    """An MLP whose parameters are laid out like ``torch.nn.utils.parameters_to_vector``.

    ``layers`` are (in, out) sizes of consecutive ``nn.Linear`` modules; ``activation``
    follows every layer but the last; ``head`` turns the last layer's output into an
    action: ``argmax`` (Discrete), ``clip`` to [low, high] (SB3 Gaussian mean),
    ``tanh`` then rescale to [low, high] (SAC/TD3 squashed actors).
    """

    layers: tuple[tuple[int, int], ...]
    activation: Activation
    head: Head
    low: tuple[float, ...] = ()
    high: tuple[float, ...] = ()

    @property
    def n_weights(self) -> int:
        return sum(i * o + o for i, o in self.layers)

    @property
    def tensor_sizes(self) -> list[int]:
        """Sizes of the parameter tensors in flat order: weight, bias, weight, bias, ..."""
        return [s for i, o in self.layers for s in (i * o, o)]

    def unpack(self, flat: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """Flat vector -> [(W of shape (in, out), b of shape (out,)), ...] as contiguous float32."""
        flat = np.asarray(flat, dtype=np.float32)
        if flat.shape[-1] != self.n_weights:
            raise ValueError(f"expected {self.n_weights} weights, got {flat.shape[-1]}")
        out, pos = [], 0
        lead = flat.shape[:-1]
        for i, o in self.layers:
            w = flat[..., pos : pos + i * o].reshape(*lead, o, i)
            pos += i * o
            b = flat[..., pos : pos + o]
            pos += o
            out.append((np.ascontiguousarray(np.swapaxes(w, -1, -2)), np.ascontiguousarray(b)))
        return out

    def forward(self, params: Sequence[tuple[np.ndarray, np.ndarray]], obs: np.ndarray) -> np.ndarray:
        """Greedy actions for a batch. ``obs``: (B, d) with 2-D params, or (P, B, d) with stacked params."""
        x = np.asarray(obs, dtype=np.float32)
        last = len(params) - 1
        for n, (w, b) in enumerate(params):
            x = np.matmul(x, w)
            x += b[..., None, :] if b.ndim == 2 else b
            if n < last:
                x = _activate(x, self.activation)
        return self._head(x)

    def act(self, flat: np.ndarray, obs: np.ndarray) -> np.ndarray:
        return self.forward(self.unpack(flat), obs)

    def _head(self, x: np.ndarray) -> np.ndarray:
        if self.head == "argmax":
            return np.argmax(x, axis=-1)
        low = np.asarray(self.low, dtype=np.float32)
        high = np.asarray(self.high, dtype=np.float32)
        if self.head == "clip":
            return np.clip(x, low, high)
        return low + (np.tanh(x) + 1.0) * 0.5 * (high - low)
