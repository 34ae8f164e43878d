"""context.mode probe_equivariant: the probe reads the task's signs, the leaf's input weights take them."""

from __future__ import annotations

import numpy as np
import pytest

from rein2_tiers.config import RunConfig, load_config
from rein2_tiers.errors import Rein2Error
from rein2_tiers.evaluation import make_backend
from rein2_tiers.inner.context import probe, probe_signs
from rein2_tiers.inner.families import ACROBOT, CARTPOLE, MOUNTAINCAR
from rein2_tiers.transfer.build import conditioned_env, leaf_of, score, transfer_view, weights_for

CARTPOLE_SOLVER = np.array([0.0, 0.5, 10.0, 2.0]) / 8  # within the action Box; an argmax needs no more
"""Q1 - Q0 along this solves CartPole-v1 (and, times a member's effective signs, every hard member)."""


@pytest.mark.parametrize("family", [CARTPOLE, ACROBOT], ids=lambda f: f.env_id)
def test_the_probe_reads_every_named_members_signs(family) -> None:
    for name, kwargs in family.named().items():
        truth = np.array(family.signs(kwargs), np.float32)
        for seed in range(5):
            magnitudes, signs, steps = probe_signs(family.env_id, kwargs, seed)
            assert np.array_equal(signs, truth), (name, seed)
            features, probe_steps = probe(family.env_id, kwargs, seed)
            assert np.array_equal(magnitudes, np.abs(features)) and steps == probe_steps


def test_a_family_without_a_sign_reading_is_a_config_error() -> None:
    with pytest.raises(Rein2Error, match="MountainCarFamily-v0 has no sign reading"):
        probe_signs(MOUNTAINCAR.env_id, {}, 0)


def _equivariant(mode: str = "probe_equivariant", **outer: object):
    data = load_config("configs/transfer/factory_conditioned_probe.yaml").model_dump()
    meta = data["hierarchy"]["nodes"][0]
    meta["context"]["mode"] = mode
    meta["outer"].update(outer)
    return transfer_view(RunConfig.model_validate(data))


def _solver_action(leaf) -> np.ndarray:
    """The action that writes CARTPOLE_SOLVER for the unflipped task (its absolute weights / scales)."""
    weights = np.zeros(leaf.spec.n_weights, np.float32)
    weights[4:8], weights[0:4] = CARTPOLE_SOLVER / 2, -CARTPOLE_SOLVER / 2  # rows: Q0, Q1; then biases
    return weights / leaf.subset.scale


def test_one_action_solves_every_sign_pattern_through_the_read_signs() -> None:
    backend = make_backend("vector")
    tasks = [CARTPOLE.named()[n] for n in ("default", "flip-angle", "flip-angle-spin", "reversed-angle-long")]
    cfg = _equivariant()
    env = conditioned_env(cfg, tasks, 0, backend)
    env.seed(0)
    obs = env.reset()
    assert np.all(obs >= 0)  # magnitudes only: the signs went to the leaves
    action = _solver_action(leaf_of(env, 0))
    for i, kwargs in enumerate(tasks):
        leaf = leaf_of(env, i)
        assert np.array_equal(leaf.input_signs, np.array(CARTPOLE.signs(kwargs), np.float32))
        agent = weights_for(env, action, i)
        first = agent[:8].reshape(2, 4)
        assert np.allclose(first, np.stack([-CARTPOLE_SOLVER / 2, CARTPOLE_SOLVER / 2]) * leaf.input_signs)
        assert score(backend, leaf, agent, range(20))[0] == 500.0
    _, _, _, infos = env.step(np.stack([action] * len(tasks)))
    assert [info["scores"]["inner"] for info in infos] == [500.0] * len(tasks)
    # the plain probe context writes the same action as one agent for every task: it fails the flipped ones
    plain = conditioned_env(_equivariant("probe"), tasks, 0, backend)
    plain.seed(0)
    plain.reset()
    assert [
        score(backend, leaf_of(plain, i), weights_for(plain, action, i), range(20))[0] < 475 for i in range(4)
    ] == [
        False,
        True,
        True,
        True,
    ]
    backend.close()


def test_equivariance_needs_a_parent_that_writes_the_leaf_whole() -> None:
    backend = make_backend("vector")
    with pytest.raises(Rein2Error, match=r"strategy full, outer\.action_mode absolute"):
        conditioned_env(_equivariant(action_mode="offset"), [{}], 0, backend)
    backend.close()


def test_a_trained_equivariant_top_names_one_agent_per_physics_and_generate_saves_it(tmp_path) -> None:
    """Members that differ only in signs get one agent, seen through each member's flips."""
    from stable_baselines3 import DQN

    from rein2_tiers.inner.acrobot_family import acrobot_heldout_members
    from rein2_tiers.run import train
    from rein2_tiers.transfer.build import generate_zero_shot, load_transfer, run_config
    from rein2_tiers.transfer.generate import generate

    cfg = load_transfer("configs/transfer/acrobot_conditioned_equivariant.yaml")
    run = train(run_config(cfg, 0, 48), out_dir=tmp_path)  # one rollout: 4 steps x 12 members
    model = run.models["meta"]
    backend = make_backend("vector")
    held = acrobot_heldout_members()
    agents = {}
    for name in ("acro-flip-spins", "acro-mirror"):
        weights, cost, env = generate_zero_shot(cfg, model, held[name], 5, backend)
        agents[name] = (weights, leaf_of(env).input_signs)
        assert cost == 10  # the probe: 5 pushes each way, charged
    default, none = generate_zero_shot(cfg, model, {}, 5, backend)[0], np.ones(6, np.float32)
    backend.close()
    spins, signs = agents["acro-flip-spins"]
    assert np.array_equal(signs, np.array(ACROBOT.signs(held["acro-flip-spins"]), np.float32))
    assert np.allclose(spins[:18].reshape(3, 6), default[:18].reshape(3, 6) * signs)
    assert np.array_equal(spins[18:], default[18:])  # the biases are the same
    _, mirror_signs = agents["acro-mirror"]  # the mirror image of Acrobot-v1 is Acrobot-v1: no flips
    assert np.array_equal(mirror_signs, none)
    result = generate(run.run_dir, held["acro-flip-spins"], out=tmp_path / "a.zip", seed=5, budget=300)
    saved = DQN.load(tmp_path / "a.zip", device="cpu").q_net.state_dict()
    first = next(v for k, v in saved.items() if k.endswith("weight")).numpy()
    if result.how == "zero-shot":  # a one-rollout top rarely solves; then the agent is its best candidate
        assert np.allclose(first, spins[:18].reshape(3, 6))
    else:
        assert first.shape == (3, 6) and result.solved == (result.score >= -100.0)


def test_the_best_linear_rule_reaches_a_solver_on_a_wide_subset_not_on_the_papers_one(tmp_path) -> None:
    """cross-seed-reach: per-seed least squares solves seed 11's leaf with 20 % of its net, not with 1 %."""
    import json

    from rein2_tiers.experiments.cross_seed_reach import CrossSeedReachArgs, run_cross_seed_reach

    args = CrossSeedReachArgs(seeds=[11], fractions=[0.01, 0.2], kappas=[0.3], out=tmp_path)
    run_cross_seed_reach(args)
    narrow, wide = (json.loads((tmp_path / f"fraction{f}.json").read_text()) for f in ("0.01", "0.2"))
    assert (narrow["subset_size"], wide["subset_size"]) == (46, 922)
    assert narrow["scores"]["0.3"]["11"] < 100 and wide["scores"]["0.3"]["11"] == 500.0
