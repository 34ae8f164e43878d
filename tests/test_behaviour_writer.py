"""The behaviour writer and the cross-seed-writer top: real leaves of the paper's two-tier config."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import ROOT

from rein2_tiers.config import RunConfig, load_config
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import make_backend
from rein2_tiers.experiments.cross_seed_reach import CONTROLLER
from rein2_tiers.experiments.cross_seed_writer import CrossSeedWriterArgs, run_cross_seed_writer
from rein2_tiers.transfer.build import TransferConfig, leaf_of, score, task_envs
from rein2_tiers.transfer.writer import WriterSettings, probe_states, write_behaviour, written_agent

CONFIG = ROOT / "configs" / "cartpole_ppo_dqn.yaml"


def _leaf(seed: int, fraction: float = 0.05, **outer: object):
    data = copy.deepcopy(load_config(CONFIG).model_dump())
    data["hierarchy"]["edges"][0]["strategy"]["fraction"] = fraction
    data["hierarchy"]["nodes"][0]["outer"].update(outer)
    cfg = TransferConfig(run=RunConfig.model_validate(data), context="zeros", members=[{}])
    backend = make_backend("vector")
    return leaf_of(task_envs(cfg, [{}], seed, backend)), backend


def test_the_written_leaf_follows_the_rule_within_the_bound_and_solves_cartpole() -> None:
    leaf, backend = _leaf(1)
    settings = WriterSettings()
    offsets = write_behaviour(leaf, CONTROLLER, 0.0, settings)
    assert offsets.shape == (leaf.subset.size,) and np.abs(offsets).max() <= leaf.subset.bound
    assert np.array_equal(offsets, write_behaviour(leaf, CONTROLLER, 0.0, settings))  # deterministic
    weights = written_agent(leaf, offsets)
    changed = np.flatnonzero(weights != leaf.weights)
    assert set(changed) <= set(leaf.subset.indices)  # only the leaf's own subset moves
    states = probe_states(settings)
    rule = states @ np.array(CONTROLLER) > 0
    agree = (leaf.spec.act(weights, states) == 1) == rule
    untouched = (leaf.spec.act(leaf.weights, states) == 1) == rule
    assert agree.mean() > 0.95 > untouched.mean()
    assert score(backend, leaf, weights, range(5))[0] == 500.0
    backend.close()


def test_each_seed_gets_its_own_offsets_and_anothers_do_not_solve_it() -> None:
    (one, backend), (two, _) = _leaf(0), _leaf(1)
    settings = WriterSettings()
    a, b = (write_behaviour(leaf, CONTROLLER, 0.0, settings) for leaf in (one, two))
    assert not np.array_equal(one.subset.indices, two.subset.indices) and not np.allclose(a, b)
    assert score(backend, two, written_agent(two, b), range(5))[0] == 500.0
    assert score(backend, two, written_agent(two, a), range(5))[0] < 100.0
    backend.close()


def test_the_writer_names_a_leaf_it_cannot_write() -> None:
    data = load_config(ROOT / "configs" / "mountaincar_ppo_dqn.yaml").model_dump()
    cfg = TransferConfig(run=RunConfig.model_validate(data), context="zeros", members=[{}])
    backend = make_backend("vector")
    leaf = leaf_of(task_envs(cfg, [{}], 0, backend))  # MountainCar: three actions
    with pytest.raises(ConfigError, match="two discrete actions; inner has 3"):
        write_behaviour(leaf, (1.0, 1.0), 0.0, WriterSettings(state_scale=(0.5, 0.05)))
    backend.close()


def test_the_writer_refuses_absolute_mode_and_a_wrong_number_of_gains() -> None:
    leaf, backend = _leaf(0, action_mode="absolute")
    with pytest.raises(ConfigError, match="relative offsets"):
        write_behaviour(leaf, CONTROLLER, 0.0, WriterSettings())
    leaf, _ = _leaf(0)
    with pytest.raises(ConfigError, match="3 gains and 4 state scales for inner's 4 observation dimensions"):
        write_behaviour(leaf, CONTROLLER[:3], 0.0, WriterSettings())
    backend.close()


@pytest.mark.slow
def test_a_top_trained_on_one_seed_writes_solvers_for_two_others(tmp_path: Path, monkeypatch) -> None:
    """cross-seed-writer, as the tuning study runs it (256 meta-steps on seed 0, leaves of seeds 1 and 2)."""
    monkeypatch.chdir(ROOT)
    torch.manual_seed(0)
    args = CrossSeedWriterArgs(
        fraction=0.05, train_seeds=[0], test_seeds=[1, 2], meta_steps=256, out=tmp_path
    )
    run_cross_seed_writer(args)
    result = json.loads((tmp_path / "writer.json").read_text())
    assert result["subset_size"] == 230 and result["solved"] == 2 and result["transplant_solved"] == 0
    assert 0 < result["train_inner_steps"] <= 256 * 3 * 500
    assert result["pairwise_offset_distance"]["min"] > 1.0  # the two written agents differ
    record = ROOT / "benchmarks/results/cross_seed/outputs.jsonl"
    lines = [json.loads(line) for line in record.read_text().splitlines()]
    committed = next(line["data"] for line in lines if line["file"] == "writer_tune/fraction0.05.json")
    assert [r["score"] for r in result["rows"]] == [
        r["score"] for r in committed["rows"]
    ]  # the study's trial
