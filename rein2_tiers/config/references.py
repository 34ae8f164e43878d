"""Reference scores of the classic-control envs, for per-env normalisation (DESIGN.md)."""

from __future__ import annotations

from rein2_tiers.config.schema import ReferenceScores

REFERENCE_SCORES: dict[str, ReferenceScores] = {
    "CartPole-v1": ReferenceScores(random=22.0, solved=475.0),
    # The physics family shares CartPole's: its variants (inner.family.cartpole_variants) move a
    # uniform-random policy's mean return by a few steps at most (tests/test_cartpole_family.py).
    "CartPoleFamily-v0": ReferenceScores(random=22.0, solved=475.0),
    "Acrobot-v1": ReferenceScores(random=-500.0, solved=-100.0),
    # Acrobot's family (inner.acrobot_family) shares Acrobot-v1's: a random policy stays near -500.
    "AcrobotFamily-v0": ReferenceScores(random=-500.0, solved=-100.0),
    "MountainCar-v0": ReferenceScores(random=-200.0, solved=-110.0),
    # MountainCar's family (inner.mountaincar_family) shares MountainCar-v0's: a random policy never
    # reaches the goal in 200 steps on any member.
    "MountainCarFamily-v0": ReferenceScores(random=-200.0, solved=-110.0),
}
"""Built-in (random policy, solved) scores; a leaf's ``reference:`` overrides them."""


def normalize(score: float, reference: ReferenceScores | None, env_id: str | None) -> float:
    """(score - random) / (solved - random), with built-in references for classic control."""
    ref = reference or (REFERENCE_SCORES.get(env_id) if env_id else None)
    if ref is None:
        return score
    return (score - ref.random) / (ref.solved - ref.random)
