"""The conditioned top beyond CartPole (rein2_tiers.transfer.families): the family is the leaf env's.

The generalisation must not move a CartPole figure: a committed zero-shot score and a committed
adaptation race are reproduced bit for bit from the committed top.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import ROOT
from stable_baselines3 import PPO

from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import make_backend
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import family, leaf_of, load_transfer, resolve, score
from rein2_tiers.transfer.context import context_size
from rein2_tiers.transfer.families import family_of, solve_threshold
from rein2_tiers.transfer.race import CONFIRM_EPISODES, CONFIRM_SEEDS
from rein2_tiers.transfer.train import generate

HELDOUT = ROOT / "benchmarks" / "results" / "transfer_heldout"
PROBE_YAML = ROOT / "configs" / "transfer" / "factory_conditioned_probe.yaml"


@pytest.fixture(scope="module")
def backend():
    b = make_backend("vector")
    yield b
    b.close()


def test_the_family_and_its_threshold_come_from_the_leaf_env() -> None:
    fam = family(load_transfer(PROBE_YAML))
    assert fam.env_id == "CartPoleFamily-v0" and fam.threshold == 475.0
    assert family_of("rein2_tiers:CartPoleFamily-v0") is fam
    assert solve_threshold("Acrobot-v1") == -100.0
    assert context_size("probe") == 8 and context_size("descriptor") == 10
    with pytest.raises(ConfigError, match="no task family for leaf env 'Pendulum-v1'"):
        family_of("Pendulum-v1")
    assert resolve("mirror") == fam.heldout()["mirror"]


def test_a_committed_cartpole_zero_shot_score_reproduces(backend) -> None:
    """transfer_study.py's zero-shot score of the seed-10 probe top on the first held-out member."""
    cfg = load_transfer(PROBE_YAML)
    model = PPO.load(HELDOUT / "probe" / "models" / "seed10.zip", device="cpu")
    committed = json.loads((HELDOUT / "probe" / "seed10.json").read_text())["members"]
    name, kwargs = next(iter(family(cfg).heldout().items()))
    weights, cost, env = generate(cfg, model, kwargs, 10 + 1000, backend)
    rng = np.random.default_rng([10, 0x25, 0])
    mean, _ = score(backend, leaf_of(env), weights, rng.integers(*CONFIRM_SEEDS, CONFIRM_EPISODES))
    assert (mean, cost) == (committed[name]["score"], committed[name]["probe_steps"])


def test_a_committed_cartpole_adaptation_race_reproduces(backend) -> None:
    """transfer_adapt.py's held-out race of the seed-10 probe top: zero-shot miss, a screened solver."""
    cfg = load_transfer(PROBE_YAML)
    model = PPO.load(HELDOUT / "probe" / "models" / "seed10.zip", device="cpu")
    path = HELDOUT / "race_adapt" / "k200_sm1_scr2_b20000_fb" / "reversed-spin-weak_seed10.json"
    committed = json.loads(path.read_text())
    r = race_adaptive(cfg, model, resolve("reversed-spin-weak"), 10, 20_000, backend, Adapt(fallback=True))
    assert {k: committed[k] for k in r.as_dict()} == r.as_dict()
