"""The factory's learning knobs: simultaneous schedule, frozen agents, held actions, shared actions,
seed names and warm starts, on the real tiny three-tier factory (real SB3 models and CartPole)."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from conftest import CONFIGS, meta_rows, replayed_mean, tiny_dict

from rein2_tiers import train
from rein2_tiers.config import parse_config
from rein2_tiers.envs.lockstep import _held_reward
from rein2_tiers.errors import ConfigError
from rein2_tiers.wiring import build_system

TINY = yaml.safe_load((CONFIGS / "tiny_three_tier.yaml").read_text())


def tiny_factory(**train_keys: Any) -> dict[str, Any]:
    data = copy.deepcopy(TINY)
    data["train"].update(meta_steps=16, **train_keys)
    return data


def node(data: dict[str, Any], node_id: str) -> dict[str, Any]:
    return next(n for n in data["hierarchy"]["nodes"] if n["id"] == node_id)


def run(data: dict[str, Any], tmp_path: Path) -> Any:
    return train(parse_config(data), out_dir=tmp_path)


def test_simultaneous_every_agent_learns_at_every_step(tmp_path: Path) -> None:
    result = run(tiny_factory(schedule="simultaneous"), tmp_path)
    assert result.meta_steps == 16 and len(meta_rows(result.run_dir)) == 16
    for agent in ("top", "mid_ppo", "mid_a2c"):  # round-robin would give each a share of the steps
        assert result.models[agent].num_timesteps == 16
        assert result.models[agent].policy.optimizer.state  # the optimizer has stepped (Adam/RMSprop state)


def test_simultaneous_same_seed_same_numbers(tmp_path: Path) -> None:
    first = meta_rows(run(tiny_factory(schedule="simultaneous"), tmp_path / "a").run_dir)
    second = meta_rows(run(tiny_factory(schedule="simultaneous"), tmp_path / "b").run_dir)
    strip = [{k: v for k, v in r.items() if "time" not in k} for r in first]
    assert strip == [{k: v for k, v in r.items() if "time" not in k} for r in second]


def test_round_robin_and_simultaneous_differ(tmp_path: Path) -> None:
    a = meta_rows(run(tiny_factory(schedule="simultaneous"), tmp_path / "a").run_dir)
    b = meta_rows(run(tiny_factory(), tmp_path / "b").run_dir)
    assert [r["cart_a/score"] for r in a] != [r["cart_a/score"] for r in b]


@pytest.mark.parametrize("schedule", ["round_robin", "simultaneous"])
def test_frozen_agent_keeps_its_initial_weights(tmp_path: Path, schedule: str) -> None:
    data = tiny_factory(schedule=schedule, frozen=["top"])
    before = build_system(parse_config(data)).learners["top"].get_flat()
    result = run(data, tmp_path)
    from rein2_tiers.learners.sb3 import SB3Learner

    assert result.models["top"].num_timesteps == 0
    np.testing.assert_array_equal(SB3Learner(result.models["top"]).get_flat(), before)
    assert result.models["mid_ppo"].num_timesteps > 0


def test_frozen_must_name_agents_and_leave_one_learning() -> None:
    from rein2_tiers.hierarchy import build_graph

    with pytest.raises(ConfigError, match=r"train\.frozen: .*not agents"):
        build_graph(parse_config(tiny_factory(frozen=["cart_a"])))
    with pytest.raises(ConfigError, match="nothing would learn"):
        build_graph(parse_config(tiny_factory(frozen=["top", "mid_ppo", "mid_a2c"])))


def test_held_action_makes_fewer_agent_steps(tmp_path: Path) -> None:
    data = tiny_factory(schedule="simultaneous")
    node(data, "top")["outer"]["act_every"] = 4
    result = run(data, tmp_path)
    assert result.models["top"].num_timesteps == 16 // 4
    assert result.models["mid_ppo"].num_timesteps == 16
    assert len(meta_rows(result.run_dir)) == 16


def test_held_reward_rules() -> None:
    assert _held_reward([1.0, 2.0, 6.0], "mean") == 3.0
    assert _held_reward([1.0, 2.0, 6.0], "last") == 6.0
    assert _held_reward([1.0, 2.0, 6.0], "improvement") == 5.0


def test_simultaneous_cannot_resume(tmp_path: Path) -> None:
    cfg = parse_config(tiny_factory(schedule="simultaneous"))
    result = train(cfg, out_dir=tmp_path)
    (result.run_dir / "result.json").unlink()  # as if it had been stopped before the end
    with pytest.raises(ConfigError, match=r"simultaneous runs .* cannot resume"):
        train(cfg, resume=result.run_dir)


def test_bundled_factory_cartpole_is_a_family() -> None:
    """Shared action + seed names: one vector, read identically by interchangeable members."""
    from rein2_tiers.config import load_config

    system = build_system(load_config(CONFIGS / "factory_cartpole.yaml"), live_children=True)
    top = system.outer_envs["top"]
    assert top.action_space.shape == (46,)
    mids = [c for c in top.children]
    assert all(c.subset.action == slice(0, 46) for c in mids)
    leaves = ["leaf_a", "leaf_b", "leaf_c"]
    flats = [system.learners[n].get_flat() for n in leaves]
    assert all(np.array_equal(flats[0], f) for f in flats[1:])
    subsets = [system.subsets[(f"mid_{n[-1]}", n)].indices for n in leaves]
    assert all(np.array_equal(subsets[0], s) for s in subsets[1:])
    action = np.linspace(-1, 1, 46).astype(np.float32)
    top.prepare(action)  # the write: the same values in every middle node
    written = [c.weights[c.subset.indices] for c in mids]
    assert all(np.array_equal(written[0], w) for w in written[1:])
    system.close()


def test_shared_action_needs_one_subset_size() -> None:
    data = tiny_factory()
    node(data, "top")["outer"]["shared_action"] = True
    data["hierarchy"]["edges"][0]["strategy"] = {"name": "random", "size": 5}
    with pytest.raises(ConfigError, match=r"shared_action: .*one size"):
        build_system(parse_config(data))


def test_init_from_starts_from_a_saved_model(tmp_path: Path) -> None:
    from rein2_tiers.learners.sb3 import SB3Learner

    first = train(parse_config(tiny_dict()), out_dir=tmp_path / "a")
    saved = first.run_dir / "models" / "meta.zip"
    data = tiny_dict()
    data["hierarchy"]["nodes"][0]["learner"]["init_from"] = str(saved)
    system = build_system(parse_config(data))
    np.testing.assert_array_equal(
        system.learners["meta"].get_flat(), SB3Learner(first.models["meta"]).get_flat()
    )
    system.close()
    data["hierarchy"]["nodes"][0]["learner"]["init_from"] = str(tmp_path / "missing.zip")
    with pytest.raises(ConfigError, match=r"learner.init_from: no such file"):
        build_system(parse_config(data))
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"not a zip")
    data["hierarchy"]["nodes"][0]["learner"]["init_from"] = str(bad)
    with pytest.raises(ConfigError, match="cannot start from"):
        build_system(parse_config(data))


@pytest.mark.parametrize("batched", [True, False])
def test_rolled_out_leaves_are_recorded(tmp_path: Path, batched: bool) -> None:
    """Only the top learns: the leaves, scored inside the middle nodes' rollouts, still get rows."""
    data = tiny_factory()
    for mid in ("mid_ppo", "mid_a2c"):
        node(data, mid)["trainable"] = False
    data["evaluation"]["batch_rollouts"] = batched
    result = run(data, tmp_path)
    rows = meta_rows(result.run_dir)
    assert len(rows) == 16
    for leaf in ("cart_a", "cart_b", "cart_c"):
        scores = [float(r[f"{leaf}/score"]) for r in rows]
        assert all(s >= 8 for s in scores)  # a CartPole episode lasts at least 8 steps
        assert float(rows[-1][f"{leaf}/best"]) == max(float(r[f"{leaf}/best"]) for r in rows)
        assert result.leaves[leaf].mean == pytest.approx(replayed_mean(result.leaves[leaf]))
