"""Learners: SB3 algorithms seen as flat vectors of acting weights."""

from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.learners.sb3 import SB3Learner, build_model

__all__ = ["MLPSpec", "SB3Learner", "build_model"]
