"""Contestants that need an optional package name it, and the extra that installs it, in one line."""

from __future__ import annotations

import importlib.util

from rein2_tiers.errors import Rein2Error

NEEDS = {"ars": ("sb3_contrib", "sb3-contrib"), "cmaes": ("cma", "cma"), "cmaes_linear": ("cma", "cma")}
"""Contestant -> (module it imports, the distribution that provides it)."""


def require(contestant: str) -> None:
    """A :class:`Rein2Error` when ``contestant``'s optional package is not installed."""
    if contestant not in NEEDS:
        return
    module, dist = NEEDS[contestant]
    if importlib.util.find_spec(module) is None:
        raise Rein2Error(
            f"contestant {contestant!r} needs {dist}, which is not installed: "
            "pip install 'rein2_tiers[bench]'"
        )
