"""The factory: the hierarchy as a PettingZoo ParallelEnv, and training it node by node.

Everything runs on the serial backend with [16] nets and one or two episodes per agent,
so the whole file takes seconds.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import CountingBackend, read_csv
from factory_helpers import (
    BUNDLED,
    CONFIGS,
    factory_of,
    mixed_cfg,
    node,
    pettingzoo_checks,
    sampled_actions,
    shrink,
)

from rein2_tiers.config import load_config, parse_config
from rein2_tiers.envs.children import MetaChild
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation.base import EvalJob, EvalResult
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.run import train
from rein2_tiers.wiring import build_system


# -- PettingZoo API on every bundled config ---------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("path", BUNDLED, ids=[p.stem for p in BUNDLED])
def test_pettingzoo_api_on_bundled_config(path: Path) -> None:
    cfg = shrink(load_config(path))
    pettingzoo_checks(lambda: factory_of(cfg))


def test_pettingzoo_api_on_deep_mixed_forest() -> None:
    cfg = mixed_cfg()
    env = factory_of(cfg)
    assert sorted(env.possible_agents) == ["deep", "m_sac", "r1", "r2"]  # m_td3 is trainable: false
    pettingzoo_checks(lambda: factory_of(cfg), num_cycles=6)


@pytest.mark.parametrize("path", BUNDLED, ids=[p.stem for p in BUNDLED])
def test_bundled_configs_use_the_default_backend(path: Path) -> None:
    """Only the tiny test configs may pick the serial reference backend."""
    cfg = load_config(path)
    assert cfg.evaluation.backend == "vector" or path.stem.startswith("tiny_")


# -- semantics --------------------------------------------------------------------------
def test_two_tier_factory_equals_the_plain_outer_env() -> None:
    cfg = load_config(CONFIGS / "tiny_two_tier.yaml")
    factory = factory_of(cfg)
    plain = build_system(cfg, SerialBackend()).outer_envs["meta"]
    assert factory.possible_agents == ["meta"]
    rng = np.random.default_rng(7)
    for seed in (3, 11):  # two episodes: reset must restart both identically
        obs_f, _ = factory.reset(seed=seed)
        obs_p, _ = plain.reset(seed=seed)
        np.testing.assert_array_equal(obs_f["meta"], obs_p)
        for _ in range(cfg.hierarchy.nodes[0].outer.horizon):
            action = rng.uniform(-1, 1, plain.action_space.shape).astype(np.float32)
            obs_f, rew_f, term_f, trunc_f, info_f = factory.step({"meta": action})
            obs_p, rew_p, term_p, trunc_p, info_p = plain.step(action)
            np.testing.assert_array_equal(obs_f["meta"], obs_p)
            assert rew_f["meta"] == rew_p
            assert (term_f["meta"], trunc_f["meta"]) == (term_p, trunc_p)
            assert info_f["meta"]["scores"] == info_p["scores"]
            assert info_f["meta"]["inner_steps"] == info_p["inner_steps"]
        assert trunc_p and factory.agents == []


def test_inner_steps_are_counted_per_subtree() -> None:
    cfg = mixed_cfg()
    backend = CountingBackend()
    env = build_system(cfg, backend).factory()
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(2):
        _, _, _, _, infos = env.step(sampled_actions(env, rng))
        steps = {**backend.steps, **env.last_steps}  # leaves from the backend, meta nodes from the factory
        assert steps["deep"] == steps["l2"]
        assert steps["m_td3"] == steps["l4"]
        assert steps["m_sac"] == steps["deep"] + steps["l3"]
        assert steps["r1"] == steps["m_sac"] + steps["m_td3"] + steps["l1"]
        assert steps["r2"] == steps["l5"]
        assert env.last_inner_steps == steps["r1"] + steps["r2"]
        assert infos["r1"]["inner_steps"] == steps["r1"]
        assert infos["r1"]["child_steps"] == {c: steps[c] for c in ("m_sac", "m_td3", "l1")}


def test_meta_child_scores_and_write_timing() -> None:
    """A meta child's score is its reward this step; the parent's write shows in its next action."""
    cfg = load_config(CONFIGS / "tiny_three_tier.yaml")
    system = build_system(cfg, SerialBackend(), live_children=True)
    env = system.factory()
    top = env.outer_envs["top"]
    env.reset(seed=5)
    rng = np.random.default_rng(1)
    actions = sampled_actions(env, rng)
    _, rewards, _, _, infos = env.step(actions)
    for mid in ("mid_ppo", "mid_a2c"):
        assert infos["top"]["scores"][mid] == rewards[mid]
    assert infos["top"]["scores"]["mid_frozen"] == env.last_rewards["mid_frozen"]
    values = top.weights_for(actions["top"])
    by_child = {c.node: c.subset.action for c in top.children}
    # trainable middle nodes: the write went into the SB3 model; the frozen one keeps a copy
    live = system.learners["mid_ppo"].get_flat()[system.subsets[("top", "mid_ppo")].indices]
    np.testing.assert_array_equal(live, values[by_child["mid_ppo"]])
    frozen = next(c for c in top.children if c.node == "mid_frozen")
    assert isinstance(frozen, MetaChild) and frozen.learner is None
    np.testing.assert_array_equal(frozen.current(), values[by_child["mid_frozen"]])
    # the frozen node's next action comes from the weights just written
    expected = frozen.spec.act(frozen.weights, env.observe("mid_frozen")[None])[0]
    env.step(sampled_actions(env, rng))
    generated = env.outer_envs["mid_frozen"].weights_for(expected)
    np.testing.assert_allclose(env.outer_envs["mid_frozen"].children[0].current(), generated, rtol=1e-6)


def test_all_outer_envs_share_the_reset_seed() -> None:
    env = factory_of(load_config(CONFIGS / "tiny_three_tier.yaml"))
    env.reset(seed=42)
    env.step(sampled_actions(env, np.random.default_rng(0)))
    seeds = {tuple(outer._seeds) for outer in env.outer_envs.values()}
    assert len(seeds) == 1


# -- aggregation and normalisation on a parent with several leaves -----------------------
THREE_LEAVES = """
hierarchy:
  nodes:
    - {id: meta, learner: {algo: ppo, net_arch: [16]}, outer: OUTER}
    - {id: cart, learner: {algo: dqn, net_arch: [16]}, env: CartPole-v1, REFERENCE}
    - {id: acro, learner: {algo: dqn, net_arch: [16]}, env: Acrobot-v1}
    - {id: car, learner: {algo: dqn, net_arch: [16]}, env: MountainCar-v0}
  edges:
    - {parent: meta, child: cart}
    - {parent: meta, child: acro}
    - {parent: meta, child: car}
evaluation: {backend: serial, episodes: 1}
"""


def outer_step(outer: str, reference: str = "") -> tuple[float, dict[str, float]]:
    text = THREE_LEAVES.replace("OUTER", outer).replace(", REFERENCE", reference)
    env = build_system(parse_config(yaml.safe_load(text)), SerialBackend()).outer_envs["meta"]
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.full(env.action_space.shape, 0.3, np.float32))
    return reward, info["scores"]


@pytest.mark.parametrize(
    ("outer", "reference", "expected"),
    [
        ("{aggregate: mean}", "", lambda s: np.mean(list(s.values()))),
        ("{aggregate: min}", "", lambda s: min(s.values())),
        (
            "{aggregate: weighted, child_weights: {cart: 2.0, acro: 1.0, car: 1.0}}",
            "",
            lambda s: (2 * s["cart"] + s["acro"] + s["car"]) / 4,
        ),
        (
            "{normalize: true}",
            "",
            lambda s: np.mean([(s["cart"] - 22) / 453, (s["acro"] + 500) / 400, (s["car"] + 200) / 90]),
        ),
        (
            "{normalize: true, aggregate: min}",
            ", reference: {random: 0.0, solved: 100.0}",
            lambda s: min(s["cart"] / 100, (s["acro"] + 500) / 400, (s["car"] + 200) / 90),
        ),
    ],
    ids=["mean", "min", "weighted", "normalize-builtin", "normalize-yaml-reference"],
)
def test_aggregate_and_normalize(outer: str, reference: str, expected: Callable[[dict], float]) -> None:
    reward, scores = outer_step(outer, reference)
    assert set(scores) == {"cart", "acro", "car"}
    assert reward == pytest.approx(expected(scores))


def test_normalize_without_reference_names_the_leaf() -> None:
    text = THREE_LEAVES.replace("OUTER", "{normalize: true}").replace(", REFERENCE", "")
    data = parse_config(yaml.safe_load(text))
    pendulum = node("swing", "sac", "Pendulum-v1")
    hierarchy = data.hierarchy.model_dump()
    hierarchy["nodes"].append(pendulum)
    hierarchy["edges"].append({"parent": "meta", "child": "swing"})
    cfg = parse_config({"hierarchy": hierarchy, "evaluation": {"backend": "serial"}})
    with pytest.raises(ConfigError) as err:
        build_system(cfg, SerialBackend())
    assert err.value.path == "hierarchy.nodes[4].reference"
    assert "Pendulum-v1" in err.value.message
    hierarchy["nodes"][4]["reference"] = {"random": -1200.0, "solved": -200.0}
    build_system(parse_config({"hierarchy": hierarchy, "evaluation": {"backend": "serial"}}), SerialBackend())


# -- training ---------------------------------------------------------------------------
def test_three_tier_training_run(tmp_path: Path) -> None:
    import gymnasium as gym
    from stable_baselines3 import A2C, DQN, PPO
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv

    cfg = load_config(CONFIGS / "tiny_three_tier.yaml")
    result = train(cfg, out_dir=tmp_path, backend=SerialBackend())
    run = result.run_dir
    rows = read_csv(run / "meta_steps" / "progress.csv")
    assert len(rows) == result.meta_steps >= cfg.train.meta_steps
    columns = set(rows[0])
    for meta in ("top", "mid_ppo", "mid_a2c", "mid_frozen"):
        assert f"{meta}/reward" in columns
    leaves = ("cart_a", "cart_b", "cart_c")
    for leaf in leaves:
        assert {f"{leaf}/score", f"{leaf}/best", f"{leaf}/inner_steps"} <= columns
    for row in rows:  # cumulative inner steps: a parent's = sum of its subtree's
        n = {k: int(float(v)) for k, v in row.items() if k.endswith("inner_steps")}
        assert n["mid_ppo/inner_steps"] == n["cart_a/inner_steps"]
        assert n["mid_a2c/inner_steps"] == n["cart_b/inner_steps"]
        assert n["mid_frozen/inner_steps"] == n["cart_c/inner_steps"]
        middle = ("mid_ppo", "mid_a2c", "mid_frozen")
        assert n["top/inner_steps"] == sum(n[f"{m}/inner_steps"] for m in middle)
        assert n["inner_steps"] == n["top/inner_steps"]
    assert result.inner_steps == int(float(rows[-1]["inner_steps"]))
    for agent, algo in (("top", PPO), ("mid_ppo", PPO), ("mid_a2c", A2C)):
        sb3_rows = read_csv(run / "sb3" / agent / "progress.csv")
        assert any(r["time/total_timesteps"] for r in sb3_rows), f"{agent} never finished a rollout"
        assert any(r["train/n_updates"] for r in sb3_rows), f"{agent} never trained"  # and it was logged
        algo.load(run / "models" / f"{agent}.zip", device="cpu")
    assert not (run / "models" / "mid_frozen.zip").exists()  # trainable: false learns nothing
    assert set(result.leaves) == set(leaves)
    for leaf in leaves:
        model = DQN.load(run / "prepared" / f"{leaf}.zip", device="cpu")
        # the zip acts like the reported score: SB3's own evaluate_policy on the recorded seeds
        prepared = result.leaves[leaf]
        returns = []
        for seed in prepared.seeds:
            venv = DummyVecEnv([lambda: gym.make("CartPole-v1")])
            venv.seed(seed)
            r, _ = evaluate_policy(
                model, venv, n_eval_episodes=1, deterministic=True, return_episode_rewards=True
            )
            returns.append(r[0])
        assert np.mean(returns) == pytest.approx(prepared.mean)


def test_training_a_deep_forest_with_sac_and_td3_middle_nodes(tmp_path: Path) -> None:
    result = train(mixed_cfg(), out_dir=tmp_path, backend=SerialBackend())
    rows = read_csv(result.run_dir / "meta_steps" / "progress.csv")
    assert len(rows) >= 16
    for agent in ("r1", "r2", "m_sac", "deep"):
        assert (result.run_dir / "models" / f"{agent}.zip").is_file()
    assert result.meta_steps == len(rows)
    assert set(result.leaves) == {f"l{i}" for i in range(1, 6)}


def test_agents_join_the_running_factory_episode(tmp_path: Path) -> None:
    """Round-robin blocks must not reset the factory: evaluation seeds never repeat."""
    cfg = load_config(CONFIGS / "tiny_three_tier.yaml")
    seen: list[tuple[int, ...]] = []

    class SeedLog(SerialBackend):
        def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
            seen.extend(job.seeds for job in jobs if job.name == "cart_a" and len(job.seeds) == 2)
            return super().evaluate(jobs)

    train(
        cfg.model_copy(update={"evaluation": cfg.evaluation.model_copy(update={"recheck_episodes": 3})}),
        out_dir=tmp_path,
        backend=SeedLog(),
    )
    assert len(seen) >= cfg.train.meta_steps
    assert len(set(seen)) == len(seen)
