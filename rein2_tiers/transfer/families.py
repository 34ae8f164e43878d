"""The old import path of :mod:`rein2_tiers.inner.families` (moved below the wiring)."""

from rein2_tiers.inner.families import *  # noqa: F403
from rein2_tiers.inner.families import __all__  # noqa: F401
