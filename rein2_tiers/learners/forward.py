"""The acting network as plain numpy: a picklable spec plus a flat weight vector.

Evaluation needs only ``obs -> greedy action`` for a given weight vector. Doing it in numpy
on pre-unpacked matrices skips SB3's per-call overhead (and torch), batches freely across
episodes and across agents, and ships to Ray workers as a few arrays.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

Head = Literal["argmax", "clip", "tanh"]
Activation = Literal["relu", "tanh", "identity", "elu", "leaky_relu"]


def matmul_rows(x: np.ndarray, w: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``x @ w`` as one ``(1, d) @ (d, n)`` product per row; ``w`` (d, n), or (P, d, n) for (P, B, d) rows.

    BLAS rounds a row of a batched product differently depending on how many rows the batch has
    and where the row sits in it (OpenBLAS's AVX2 kernels at every size; on another machine only
    for narrow outputs and single rows). A product per row makes a row's bits a function of that row
    and the weights only, so serial, vector, population and Ray evaluations agree bit for bit on
    any CPU, at about twice the cost of one batched product (benchmarks/eval_throughput.py).
    """
    x_rows, w_rows = row_operands(x, w)
    return np.matmul(x_rows, w_rows, out=None if out is None else out[..., None, :])[..., 0, :]


def row_operands(x: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The views ``matmul_rows`` multiplies: each row as a (1, d) matrix, ``w`` broadcast over rows."""
    return x[..., None, :], w[..., None, :, :] if w.ndim == 3 else w


def _elu(x: np.ndarray) -> np.ndarray:
    np.copyto(x, np.where(x > 0, x, np.expm1(x)))
    return x


def _leaky_relu(x: np.ndarray) -> np.ndarray:
    np.copyto(x, np.where(x > 0, x, 0.01 * x))
    return x


ACTIVATIONS: dict[Activation, Callable[[np.ndarray], np.ndarray]] = {
    "relu": lambda x: np.maximum(x, 0.0, out=x),
    "tanh": lambda x: np.tanh(x, out=x),
    "elu": _elu,
    "leaky_relu": _leaky_relu,
    "identity": lambda x: x,
}
"""Every hidden activation, applied in place; the one dispatch both forward passes use."""


def activate(x: np.ndarray, kind: Activation) -> np.ndarray:
    """The hidden activation, in place."""
    return ACTIVATIONS[kind](x)


def _transpose_into(dst: np.ndarray, src: np.ndarray) -> None:
    """``dst[...] = src.T`` in strips of 32 rows: 2-3x faster than one strided copy for big layers."""
    for r in range(0, src.shape[0], 32):
        dst[:, r : r + 32] = src[r : r + 32].T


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
    def n_out(self) -> int:
        """Width of the last layer (actions for argmax, action dims for the Box heads)."""
        return self.layers[-1][1]

    @property
    def tensor_sizes(self) -> list[int]:
        """Sizes of the parameter tensors in flat order: weight, bias, weight, bias, ..."""
        return [s for i, o in self.layers for s in (i * o, o)]

    def unpack(self, flat: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """Flat vector -> [(W (in, out), b (out,)), ...], contiguous float32."""
        return [(w[0], b[0]) for w, b in self.unpack_stack([flat])]

    def unpack_stack(
        self, flats: Sequence[np.ndarray], out: list[tuple[np.ndarray, np.ndarray]] | None = None
    ) -> list[tuple[np.ndarray, np.ndarray]]:
        """P flat vectors -> stacked [(W (P, in, out), b (P, out)), ...] for a population.

        ``out``: a previous result for as many vectors, refilled in place.
        """
        if out is None:
            out = [
                (np.zeros((len(flats), i, o), np.float32), np.zeros((len(flats), o), np.float32))
                for i, o in self.layers
            ]
        for p, flat in enumerate(flats):
            flat = np.asarray(flat, dtype=np.float32)
            if flat.shape != (self.n_weights,):
                raise ValueError(f"expected {self.n_weights} weights, got shape {flat.shape}")
            pos = 0
            for (i, o), (w, b) in zip(self.layers, out, strict=True):
                _transpose_into(w[p], flat[pos : pos + i * o].reshape(o, i))
                b[p] = flat[pos + i * o : pos + i * o + o]
                pos += i * o + o
        return out

    def forward(self, params: Sequence[tuple[np.ndarray, np.ndarray]], obs: np.ndarray) -> np.ndarray:
        """Greedy actions for a batch. ``obs``: (B, d) with 2-D params, or (P, B, d) with stacked params."""
        x = np.asarray(obs, dtype=np.float32)
        last = len(params) - 1
        for n, (w, b) in enumerate(params):
            x = matmul_rows(x, w)
            x += b[..., None, :] if b.ndim == 2 else b
            if n < last:
                x = activate(x, self.activation)
        return self.to_actions(x)

    def act(self, flat: np.ndarray, obs: np.ndarray) -> np.ndarray:
        return self.forward(self.unpack(flat), obs)

    def to_actions(self, x: np.ndarray) -> np.ndarray:
        """Last-layer outputs (..., n_out) -> actions."""
        if self.head == "argmax":
            return np.argmax(x, axis=-1)
        low = np.asarray(self.low, dtype=np.float32)
        high = np.asarray(self.high, dtype=np.float32)
        if self.head == "clip":
            return np.clip(x, low, high)
        return low + (np.tanh(x) + 1.0) * 0.5 * (high - low)
