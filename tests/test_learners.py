"""Learners: the flat vector is the acting network only, and numpy acts exactly like SB3."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from rein2_tiers.config import LearnerConfig
from rein2_tiers.learners import SB3Learner, build_model


def _learner(algo: str, env_id: str, net_arch: list[int] | None = None) -> tuple[SB3Learner, gym.Env]:
    env = gym.make(env_id)
    return SB3Learner(build_model(LearnerConfig(algo=algo, net_arch=net_arch), env, seed=0, leaf=True)), env


def test_dqn_weights_are_q_net_only_and_target_follows() -> None:
    learner, _ = _learner("dqn", "CartPole-v1")
    assert learner.n_weights == 4610  # SB3 MlpPolicy [64, 64]; parameters_to_vector() would give twice that
    policy = learner.model.policy
    assert policy.parameters_to_vector().size == 2 * 4610
    flat = np.random.default_rng(0).normal(size=4610).astype(np.float32)
    learner.set_flat(flat)
    np.testing.assert_array_equal(learner.get_flat(), flat)
    for a, b in zip(policy.q_net.parameters(), policy.q_net_target.parameters(), strict=True):
        assert torch.equal(a, b)


@pytest.mark.parametrize(("env_id", "n"), [("Acrobot-v1", 4803), ("MountainCar-v0", 4547)])
def test_dqn_default_sizes(env_id: str, n: int) -> None:
    assert _learner("dqn", env_id)[0].n_weights == n


def test_ppo_weights_exclude_the_value_head() -> None:
    learner, _ = _learner("ppo", "CartPole-v1", [16])
    policy = learner.model.policy
    expected = sum(p.numel() for p in policy.mlp_extractor.policy_net.parameters())
    expected += sum(p.numel() for p in policy.action_net.parameters())
    assert learner.n_weights == expected
    before = [p.clone() for p in policy.value_net.parameters()]
    learner.set_flat(np.zeros(learner.n_weights, np.float32))
    assert all(torch.equal(a, b) for a, b in zip(before, policy.value_net.parameters(), strict=True))


@pytest.mark.parametrize(
    ("algo", "env_id"),
    [
        ("dqn", "CartPole-v1"),
        ("ppo", "CartPole-v1"),
        ("a2c", "Acrobot-v1"),
        ("ppo", "Pendulum-v1"),
        ("sac", "Pendulum-v1"),
        ("td3", "Pendulum-v1"),
    ],
)
def test_numpy_act_matches_sb3_predict(algo: str, env_id: str) -> None:
    learner, env = _learner(algo, env_id, [32, 32])
    rng = np.random.default_rng(1)
    learner.set_flat(learner.get_flat() + rng.normal(0, 0.5, learner.n_weights).astype(np.float32))
    env.observation_space.seed(0)
    obs = np.stack([env.observation_space.sample() for _ in range(64)])
    ours = learner.act(obs)
    theirs, _ = learner.model.predict(obs, deterministic=True)
    if ours.dtype.kind == "f":
        np.testing.assert_allclose(ours, theirs.reshape(ours.shape), atol=1e-5)
    else:
        np.testing.assert_array_equal(ours, theirs)


def test_write_subset_and_nan_guard() -> None:
    learner, _ = _learner("dqn", "CartPole-v1", [16])
    idx = np.array([0, 5, 9])
    learner.write_subset(idx, np.array([1.0, 2.0, 3.0], np.float32))
    np.testing.assert_array_equal(learner.get_flat()[idx], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="NaN"):
        learner.write_subset(idx, np.array([np.nan, 0, 0], np.float32))


def test_net_arch_is_configurable() -> None:
    learner, _ = _learner("dqn", "CartPole-v1", [8])
    assert learner.n_weights == 4 * 8 + 8 + 8 * 2 + 2
