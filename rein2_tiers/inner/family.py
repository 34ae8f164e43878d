"""The CartPole family: CartPole-v1 with its physics as env kwargs, to carry a factory to unseen tasks.

``CartPoleFamily-v0`` (registered by ``import rein2_tiers``) is gymnasium's own ``CartPoleEnv``
with the five constants ``gravity``, ``masscart``, ``masspole``, ``length`` (half the pole) and
``force_mag`` set from keyword arguments; everything else (failure thresholds, spaces, reset,
reward, the 500-step limit, the 475 reward threshold) is CartPole-v1's. Its numpy batch
(:class:`rein2_tiers.inner.batch.CartPoleFamilyEpisodeBatch`) steps the same
:class:`~rein2_tiers.inner.physics.CartPoleParams`, bit for bit.
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.classic_control.cartpole import CartPoleEnv

from rein2_tiers.inner.physics import CARTPOLE_PARAM_NAMES, CARTPOLE_V1, CartPoleParams

CARTPOLE_FAMILY_ID = "CartPoleFamily-v0"
"""The gymnasium id (also ``"rein2_tiers:CartPoleFamily-v0"``, which imports the package first)."""


class CartPoleFamilyEnv(CartPoleEnv):
    """``CartPoleEnv`` whose physical constants are keyword arguments (defaults = CartPole-v1's).

    The constants are fixed at construction: ``total_mass`` and ``polemass_length`` are
    derived from them here, exactly as ``CartPoleEnv.__init__`` derives its own, so
    assigning one constant afterwards would desynchronise them (build a new env instead).
    """

    def __init__(
        self,
        *,
        gravity: float = CARTPOLE_V1.gravity,
        masscart: float = CARTPOLE_V1.masscart,
        masspole: float = CARTPOLE_V1.masspole,
        length: float = CARTPOLE_V1.length,
        force_mag: float = CARTPOLE_V1.force_mag,
        sutton_barto_reward: bool = False,
        render_mode: str | None = None,
    ) -> None:
        # Validate before building anything, so a bad value fails as a plain ValueError/TypeError.
        params = CartPoleParams(gravity, masscart, masspole, length, force_mag)
        super().__init__(sutton_barto_reward=sutton_barto_reward, render_mode=render_mode)
        self.params = params
        for name in CARTPOLE_PARAM_NAMES:
            setattr(self, name, getattr(params, name))
        self.total_mass = params.total_mass
        self.polemass_length = params.polemass_length


_VARIANTS: dict[str, dict[str, float]] = {
    "default": {},
    "long": {"length": 0.75},
    "short": {"length": 0.3},
    "heavy": {"masspole": 0.15},
    "strong": {"force_mag": 14.0},
    "weak": {"force_mag": 7.0},
    "high-gravity": {"gravity": 14.0},
}


def cartpole_variants() -> dict[str, dict[str, float]]:
    """Named physics variants of ``CartPoleFamily-v0`` (name -> env kwargs), for transfer experiments.

    Each changes one constant by at most +-50 % of CartPole-v1's, so the task stays solvable
    with a balancing policy and an untrained DQN's returns stay near CartPole's (~22); "default"
    is CartPole-v1 itself, the natural training task. A fresh dict on every call (callers may
    edit it).
    """
    return {name: dict(kwargs) for name, kwargs in _VARIANTS.items()}


def cartpole_variant_env(name: str) -> dict[str, Any]:
    """The ``env:`` mapping of a leaf config for variant ``name`` (``{id, kwargs}``)."""
    variants = cartpole_variants()
    if name not in variants:
        raise KeyError(f"unknown CartPole variant {name!r}; known: {', '.join(variants)}")
    return {"id": CARTPOLE_FAMILY_ID, "kwargs": variants[name]}
