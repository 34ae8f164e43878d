"""The conditioned top (rein2_tiers.transfer): contexts, seed-independent generation, the new-task race."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from rein2_tiers.envs.context_vec import ContextVecEnv
from rein2_tiers.errors import ConfigError
from rein2_tiers.inner.context import DESCRIPTOR_SIZE, PROBE_SIZE, descriptor, probe
from rein2_tiers.transfer.build import (
    TransferConfig,
    build_top,
    conditioned_env,
    family,
    leaf_of,
    load_transfer,
    resolve,
    score,
    task_envs,
    weights_for,
)
from rein2_tiers.transfer.race import race_top

PROBE_YAML = ROOT / "configs" / "transfer" / "factory_conditioned_probe.yaml"


def _cfg(context: str = "probe", path: Path = PROBE_YAML) -> TransferConfig:
    return load_transfer(path).model_copy(update={"context": context})


def test_descriptor_is_signs_then_log_physics() -> None:
    d = descriptor({"force_sign": -1, "obs_signs": [1, 1, -1, 1], "length": 0.5 * np.e, "force_mag": 5.0})
    assert d.shape == (DESCRIPTOR_SIZE,)
    np.testing.assert_array_equal(d[:5], [-1, 1, 1, -1, 1])
    np.testing.assert_allclose(d[5:], [0, 0, 0, 1, np.log(0.5)], atol=1e-6)
    with pytest.raises(ConfigError, match="no descriptor"):
        descriptor({"wind": 1.0})


def test_probe_reads_the_push_and_costs_its_steps() -> None:
    base, steps = probe("CartPoleFamily-v0", {}, seed=3)
    assert base.shape == (PROBE_SIZE,) and steps == 10
    # Pushing right: the cart speeds up, the pole tips back; then the reverse.
    np.testing.assert_array_equal(np.sign(base[[1, 3, 5, 7]]), [1, -1, -1, 1])
    strong, _ = probe("CartPoleFamily-v0", {"force_mag": 15.0}, seed=3)
    assert abs(strong[1]) > abs(base[1]) * 1.3  # magnitudes carry the physics
    # Signs: dimension i reads force_sign * obs_sign_i times the default's response (the mirror
    # task, every sign flipped, reads as CartPole-v1 itself: it is the same task).
    flipped, _ = probe("CartPoleFamily-v0", {"force_sign": -1, "obs_signs": [1, 1, -1, 1]}, seed=3)
    np.testing.assert_array_equal(np.sign(flipped), np.sign(base) * np.tile([-1, -1, 1, -1], 2))
    mirror, _ = probe("CartPoleFamily-v0", {"force_sign": -1, "obs_signs": [-1, -1, -1, -1]}, seed=3)
    np.testing.assert_array_equal(np.sign(mirror), np.sign(base))


def test_the_same_action_names_the_same_agent_on_every_seed(backend) -> None:
    """Linear leaf, every weight written, absolute: leaves built from other seeds get the same agent."""
    cfg = _cfg()
    action = np.random.default_rng(0).uniform(-2, 2, 10).astype(np.float32)
    seeds = list(range(100, 110))
    agents = [weights_for(task_envs(cfg, [{}], s, backend), action) for s in (0, 7)]
    np.testing.assert_array_equal(agents[0], agents[1])
    leaves = [leaf_of(task_envs(cfg, [{}], s, backend)) for s in (0, 7)]
    assert not np.array_equal(leaves[0].weights, leaves[1].weights)  # the initial nets do differ
    assert score(backend, leaves[0], agents[0], seeds) == score(backend, leaves[1], agents[1], seeds)


def test_the_paper_formulation_does_not(backend) -> None:
    run = load_transfer(PROBE_YAML).run.model_dump()
    run["hierarchy"]["nodes"][0]["outer"]["action_mode"] = "offset"
    run["hierarchy"]["nodes"][1]["learner"]["net_arch"] = [8]
    run["hierarchy"]["edges"][0]["strategy"] = {"name": "random", "fraction": 0.2}
    cfg = TransferConfig.model_validate({"run": run, "context": "zeros", "members": [{}]})
    envs = [task_envs(cfg, [{}], s, backend) for s in (0, 7)]
    action = np.zeros(leaf_of(envs[0]).subset.size, np.float32)
    a, b = (weights_for(env, action) for env in envs)
    assert not np.array_equal(a, b)  # an offset to each seed's own initial network
    assert not np.array_equal(leaf_of(envs[0]).subset.indices, leaf_of(envs[1]).subset.indices)


def test_each_task_is_observed_through_its_context_and_the_probe_is_charged(backend) -> None:
    cfg = _cfg()
    tasks = [{}, {"force_mag": 15.0}]
    env = conditioned_env(cfg, tasks, 0, backend)
    assert isinstance(env, ContextVecEnv)
    env.seed(0)
    obs = env.reset()
    assert obs.shape == (2, PROBE_SIZE) and not np.array_equal(obs[0], obs[1])
    _, _, _, infos = env.step(np.zeros((2, 10), np.float32))
    assert infos[0]["probe_steps"] == 10  # a pole under force 15 may fall before the probe ends
    for info in infos:
        assert 0 < info["probe_steps"] <= 10
        assert info["inner_steps"] == info["probe_steps"] + info["child_steps"]["inner"]
    _, _, _, infos = env.step(np.zeros((2, 10), np.float32))
    assert all(info["probe_steps"] == 0 for info in infos)  # charged once per outer episode
    signs = conditioned_env(_cfg("probe_sign"), tasks, 0, backend)
    signs.seed(0)
    np.testing.assert_array_equal(signs.reset(), np.sign(obs))  # the same probes, their signs
    desc = conditioned_env(_cfg("descriptor"), tasks, 0, backend)
    np.testing.assert_array_equal(desc.reset()[1], descriptor(tasks[1]))


def test_a_top_acts_per_child(backend) -> None:
    """One shared policy, one action per child: each child's weights follow its own context."""
    cfg = _cfg("descriptor")
    env = conditioned_env(cfg, [{}, {"length": 1.0}], 0, backend)
    top = build_top(cfg, env, 0)
    actions, _ = top.predict(env.reset(), deterministic=True)
    assert actions.shape == (2, 10) and not np.array_equal(actions[0], actions[1])


def test_race_charges_every_step_but_confirmations(backend) -> None:
    cfg = _cfg()
    result = race_top(cfg, None, {"length": 0.6}, 3, 2_000, backend)
    assert result.zero_shot_steps == 10  # the probe
    assert result.confirmations[0] == result.zero_shot_score
    if result.steps is None:
        assert result.charged >= 2_000 and result.how == "none"
    else:
        assert result.steps <= result.charged and max(result.confirmations) >= 475


def test_bad_members_and_configs_are_one_line(tmp_path) -> None:
    with pytest.raises(ConfigError, match="unknown member 'nope'"):
        resolve("nope")
    bad = tmp_path / "bad.yaml"
    bad.write_text(PROBE_YAML.read_text().replace("mode: probe", "mode: telepathy"))
    with pytest.raises(ConfigError, match="context"):
        load_transfer(bad)


def test_the_new_task_race_runs_every_factory_contestant(tmp_path) -> None:
    """A member as kwargs, a seed, a budget; tops that are missing are left out."""
    from rein2_tiers.experiments.new_task import PROBE_CONFIG, race

    missing = tmp_path / "none.zip"
    member = {"force_sign": -1, "length": 0.9}
    out = race(member, 5, 600, missing, missing, ROOT / PROBE_CONFIG, None)
    results = out["results"]
    assert set(results) == {"untrained_top", "two_tier"} and out["member"] == member
    assert results["untrained_top"]["zero_shot_steps"] == 10 and results["two_tier"]["zero_shot_steps"] == 0
    with pytest.raises(ConfigError, match="unknown member"):
        race("nope", 5, 600, missing, missing, ROOT / PROBE_CONFIG, None)


@pytest.mark.parametrize("path", sorted((ROOT / "configs" / "transfer").glob("*.yaml")), ids=lambda p: p.name)
def test_bundled_transfer_configs_load(path: Path) -> None:
    cfg = load_transfer(path)
    env_id = family(cfg).env_id  # the members are the template leaf's family's
    assert [resolve(m, env_id) for m in cfg.members] and cfg.run.hierarchy.edges[0].strategy.name == "full"
