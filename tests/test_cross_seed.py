"""The cross-seed study function: an unconditioned top on CartPole-v1 (no task family) trains."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import CONFIGS

from rein2_tiers.experiments.cross_seed import CrossSeedArgs, run_cross_seed


def test_cross_seed_runs_on_a_plain_env_and_writes_its_record(tmp_path: Path) -> None:
    config = CONFIGS / "cartpole_ppo_dqn_linear_wide_best.yaml"
    args = CrossSeedArgs(config=config, train_seeds=[0], test_seeds=[10], meta_steps=8, out=tmp_path)
    run_cross_seed(args)
    (path,) = tmp_path.iterdir()
    record = json.loads(path.read_text())
    assert path.name == "cartpole_ppo_dqn_linear_wide_best_train0.json"
    assert record["meta_steps"] == 8 and set(record["score_100_by_leaf_seed"]) == {"0", "10"}
    assert record["pretrain_inner_steps"] >= 8 * 10 * 8  # 8 meta-steps of 10 episodes of >= 8 steps
    assert all(9 <= s <= 500 for s in record["score_100_by_leaf_seed"].values())
    assert record["other_seeds_mean"] == record["score_100_by_leaf_seed"]["10"]
    run_cross_seed(args)  # a finished trial is read back, not run again
    assert json.loads(path.read_text()) == record
