"""The cheap adaptation phase (rein2_tiers.transfer.adapt): its accounting and its budget."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

from rein2_tiers.errors import ConfigError
from rein2_tiers.inner.family import hard_heldout_members
from rein2_tiers.paper_values import solve_threshold
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import load_transfer

CFG = load_transfer(ROOT / "configs" / "transfer" / "factory_conditioned_probe.yaml")
MEMBER = next(iter(hard_heldout_members().values()))

THRESHOLD = solve_threshold("CartPoleFamily-v0")


def test_a_screened_solver_is_charged_its_probe_and_every_screening_episode(backend) -> None:
    # An untrained top's wide Gaussian on seed 3 holds a solver among its first candidates.
    adapt = Adapt(candidates=50, screen_episodes=3, fallback=False)
    r = race_adaptive(CFG, None, MEMBER, 3, 2000, backend, adapt)
    assert r.how == "candidate" and r.zero_shot_score < THRESHOLD
    assert r.steps == r.charged == r.zero_shot_steps + sum(r.screened) <= 2000
    assert r.zero_shot_steps == 10  # the probe
    # CartPole's return is its length: the last three episodes screened the solver, each >= 475;
    # every earlier candidate stopped at its first episode below the threshold.
    assert all(s >= THRESHOLD for s in r.screened[-3:])
    assert r.confirmations[-1] >= THRESHOLD and len(r.confirmations) >= 2


def test_nothing_past_the_budget_counts(backend) -> None:
    r = race_adaptive(CFG, None, MEMBER, 3, 14, backend, Adapt(candidates=50, fallback=True))
    # the probe (10) plus the first screening episode (>= 8 steps) crosses 14: the race ends there
    assert r.steps is None and len(r.screened) == 1
    assert r.charged == r.zero_shot_steps + r.screened[0] > 14
    again = race_adaptive(CFG, None, MEMBER, 3, 14, backend, Adapt(candidates=50, fallback=True))
    assert again.as_dict() == r.as_dict()  # every draw is seeded by the race's seed
    few = race_adaptive(CFG, None, MEMBER, 3, 2000, backend, Adapt(candidates=2, fallback=False))
    assert few.steps is None and few.charged == few.zero_shot_steps + sum(few.screened) <= 2000
    assert 2 <= len(few.screened) <= 6


def test_bad_adapt_settings_are_one_line() -> None:
    with pytest.raises(ConfigError, match="screen_episodes"):
        Adapt(screen_episodes=0)
    assert np.isfinite(Adapt().sigma_mult)
