"""The conditioned top beyond CartPole (rein2_tiers.inner.families): the family is the leaf env's.

The generalisation must not move a CartPole figure: a committed zero-shot score and a committed
adaptation race are reproduced bit for bit from the committed top.
"""

from __future__ import annotations

import json  # noqa: F401

import numpy as np
import pytest
from conftest import ROOT
from stable_baselines3 import PPO

from rein2_tiers.envs.context_vec import ContextVecEnv
from rein2_tiers.errors import ConfigError
from rein2_tiers.inner.context import context_size, descriptor, probe
from rein2_tiers.inner.families import family_of, solve_threshold
from rein2_tiers.study.outputs import read_outputs
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import (
    build_top,
    conditioned_env,
    family,
    leaf_of,
    load_transfer,
    resolve,
    score,
)
from rein2_tiers.transfer.build import generate_zero_shot as generate
from rein2_tiers.transfer.race import CONFIRM_EPISODES, CONFIRM_SEEDS, _Confirmer
from rein2_tiers.transfer.top_file import TopFile, read_top

HELDOUT = ROOT / "benchmarks" / "results" / "transfer_heldout"
ACRO_HELDOUT = ROOT / "benchmarks" / "results" / "transfer_acrobot_heldout"
PROBE_YAML = ROOT / "configs" / "transfer" / "factory_conditioned_probe.yaml"


def test_the_family_and_its_threshold_come_from_the_leaf_env() -> None:
    fam = family(load_transfer(PROBE_YAML))
    assert fam.env_id == "CartPoleFamily-v0" and fam.threshold == 475.0
    assert family_of("rein2_tiers:CartPoleFamily-v0") is fam
    assert solve_threshold("Acrobot-v1") == -100.0
    assert context_size("probe") == 8 and context_size("descriptor") == 10
    with pytest.raises(ConfigError, match="no task family for leaf env 'Pendulum-v1'"):
        family_of("Pendulum-v1")
    assert resolve("mirror") == fam.heldout()["mirror"]


def _bundled_model(name: str, seed: int, backend) -> tuple[TopFile, PPO]:
    """A bundled top and a live PPO holding its weights (read without unpickling)."""
    top = read_top(name)
    env = conditioned_env(top.cfg, [next(iter(family(top.cfg).heldout().values()))], seed, backend)
    model = build_top(top.cfg, env, seed)
    model.set_parameters(top.parameters, exact_match=True, device="cpu")
    return top, model


def test_a_committed_cartpole_zero_shot_score_reproduces(backend) -> None:
    """transfer-tops' zero-shot score of the seed-13 probe top (the bundled one), first held-out member."""
    top, model = _bundled_model("cartpole-family", 13, backend)
    committed = read_outputs(HELDOUT)["probe/seed13.json"]["members"]
    name, kwargs = next(iter(family(top.cfg).heldout().items()))
    weights, cost, env = generate(top.cfg, model, kwargs, 13 + 1000, backend)
    rng = np.random.default_rng([13, 0x25, 0])
    mean, _ = score(backend, leaf_of(env), weights, rng.integers(*CONFIRM_SEEDS, CONFIRM_EPISODES))
    assert (mean, cost) == (committed[name]["score"], committed[name]["probe_steps"])


def test_a_committed_cartpole_adaptation_race_reproduces(backend) -> None:
    """transfer-adapt's race of the seed-13 probe top (bundled): zero-shot miss, then a solver."""
    top = read_top("cartpole-family")
    committed = read_outputs(HELDOUT)["race_adapt/k200_sm1_scr2_b20000_fb/reversed-angle-long_seed13.json"]
    member = resolve("reversed-angle-long")
    r = race_adaptive(top.cfg, top.parameters, member, 13, 20_000, backend, Adapt(fallback=True))
    assert {k: committed[k] for k in r.as_dict()} == r.as_dict()


ACROBOT_YAML = ROOT / "configs" / "transfer" / "acrobot_conditioned_probe.yaml"


def test_the_acrobot_probe_reads_its_signs() -> None:
    base, steps = probe("AcrobotFamily-v0", {}, seed=3)
    assert base.shape == (12,) and steps == 10 and context_size("probe", "AcrobotFamily-v0") == 12
    # An observation flip multiplies that dimension's change exactly; torque +1 then -1 on the
    # default member: sin2 rises then falls, dtheta2 likewise.
    signs = [1, -1, 1, 1, 1, -1]
    flipped, _ = probe("AcrobotFamily-v0", {"obs_signs": signs}, seed=3)
    np.testing.assert_array_equal(flipped, base * np.tile(signs, 2).astype(np.float32))
    np.testing.assert_array_equal(np.sign(base[[3, 5, 9, 11]]), [1, 1, -1, -1])
    reversed_, _ = probe("AcrobotFamily-v0", {"torque_sign": -1}, seed=3)
    np.testing.assert_array_equal(np.sign(reversed_[[3, 5, 9, 11]]), [-1, -1, 1, 1])
    assert descriptor({"torque_sign": -1}, "AcrobotFamily-v0").shape == (13,)


def test_an_acrobot_race_confirms_against_minus_100(backend) -> None:
    cfg = load_transfer(ACROBOT_YAML)
    assert family(cfg).threshold == -100.0 and len(cfg.members) == 12
    env = conditioned_env(cfg, [resolve("acro-mirror", "AcrobotFamily-v0")], 3, backend)
    assert isinstance(env, ContextVecEnv)
    env.seed(3)
    assert env.reset().shape == (1, 12) and env.pending.tolist() == [10]
    assert _Confirmer(backend, env, 3).threshold == -100.0


def test_the_acrobot_screening_cut_changes_no_verdict_only_the_cost(backend) -> None:
    """A committed Acrobot adaptation race (the bundled seed-15 top; failed screenings, then a
    solver) rerun with ``cut``: the same candidates fail and the same one is confirmed, each failure
    stopped at 101."""
    top = read_top("acrobot-family")
    committed = read_outputs(ACRO_HELDOUT)["race_adapt/k200_sm1_scr2_b20000_fb/acro-flip-spins_seed15.json"]
    member = resolve("acro-flip-spins", "AcrobotFamily-v0")
    r = race_adaptive(top.cfg, top.parameters, member, 15, 20_000, backend, Adapt(fallback=True, cut=True))
    assert family_of("AcrobotFamily-v0").screen_cut == 101
    assert family_of("CartPoleFamily-v0").screen_cut is None
    assert r.how == committed["how"] == "candidate" and r.confirmations == committed["confirmations"]
    assert len(r.screened) == len(committed["screened"])
    for cut, full in zip(r.screened, committed["screened"], strict=True):
        assert cut == min(full, 101)  # a passing episode (<= 101 steps) is untouched
    assert r.steps == committed["steps"] - sum(committed["screened"]) + sum(r.screened) < committed["steps"]
