"""The old import path of :mod:`rein2_tiers.envs.context_vec` (moved below the wiring)."""

from rein2_tiers.envs.context_vec import *  # noqa: F403
from rein2_tiers.envs.context_vec import __all__  # noqa: F401
