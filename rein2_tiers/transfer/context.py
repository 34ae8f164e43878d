"""The old import path of :mod:`rein2_tiers.inner.context` (moved below the wiring)."""

from rein2_tiers.inner.context import *  # noqa: F403
from rein2_tiers.inner.context import __all__  # noqa: F401
