"""The hard CartPole family: sign transforms (``force_sign``, ``obs_signs``) in gymnasium and the batch.

Bit identity step by step (the batch against ``gymnasium.make``, states included, as
``tests/test_batched_envs.py`` checks the physics family), the kwargs' checks, and the named
training / held-out members: disjoint sign combinations or physics, and policies that differ.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from conftest import tiny_dict
from test_batched_envs import SEEDS, assert_same_episodes, make_policy

from rein2_tiers.config import parse_config
from rein2_tiers.errors import ConfigError
from rein2_tiers.hierarchy import build_graph
from rein2_tiers.inner.batch import CartPoleFamilyEpisodeBatch, make_episode_batch
from rein2_tiers.inner.family import (
    CARTPOLE_FAMILY_ID,
    HARD_TRAINING_RANGE,
    effective_signs,
    hard_heldout_members,
    hard_member_env,
    hard_training_members,
    task_descriptor,
)
from rein2_tiers.inner.physics import CARTPOLE_PARAM_NAMES

BASE = np.array([0.0, 0.5, 10.0, 2.0])  # a linear balancing controller for CartPole-v1


def _signed_policy(kwargs: dict[str, Any], explore: float) -> Any:
    """``make_policy``'s random table mixed with the sign-aware balancing controller."""
    table = make_policy("CartPole-v1", len(SEEDS), None)
    coin = np.random.default_rng(7).random((1000, len(SEEDS)))
    w = np.array(effective_signs(kwargs)) * BASE
    # Elementwise, not ``obs @ w``: a matrix product may round a row differently from a vector product.
    balance = lambda obs: (w[1] * obs[:, 1] + w[2] * obs[:, 2] + w[3] * obs[:, 3] > 0).astype(np.int64)  # noqa: E731
    return lambda obs, t, idx: np.where(coin[t, idx] < explore, table(obs, t, idx), balance(obs))


SIGN_CASES = [
    ({"force_sign": -1}, 0.0),  # balances to truncation at 500
    ({"force_sign": -1}, None),  # random actions: short episodes
    ({"obs_signs": [1, 1, -1, 1]}, 0.2),
    ({"obs_signs": (-1, -1, -1, -1), "force_sign": -1.0}, 0.3),  # floats equal to +-1 are accepted
    ({"obs_signs": [1, -1, 1, -1], "length": 0.9, "force_mag": 6, "sutton_barto_reward": True}, 0.1),
    *[(kw, 0.15) for kw in hard_heldout_members().values()],
]


@pytest.mark.parametrize(("kwargs", "explore"), SIGN_CASES)
def test_signed_batch_matches_gymnasium_step_by_step(kwargs: dict[str, Any], explore: float | None) -> None:
    batch = make_episode_batch(CARTPOLE_FAMILY_ID, kwargs, len(SEEDS))
    assert isinstance(batch, CartPoleFamilyEpisodeBatch)
    assert batch.observation_space == gym.make(CARTPOLE_FAMILY_ID, **kwargs).observation_space
    policy = (
        make_policy("CartPole-v1", len(SEEDS), None) if explore is None else _signed_policy(kwargs, explore)
    )
    lengths = assert_same_episodes(CARTPOLE_FAMILY_ID, kwargs, batch, policy, compare_states=True)
    if explore == 0.0:
        assert lengths == [500] * len(SEEDS)


def test_signs_transform_observation_and_push_exactly() -> None:
    """Same seed, same physics: flipped dimensions are negated bits; a reversed push mirrors the cart."""
    plain = gym.make(CARTPOLE_FAMILY_ID)
    signed = gym.make(CARTPOLE_FAMILY_ID, obs_signs=[-1, 1, -1, 1])
    reversed_ = gym.make(CARTPOLE_FAMILY_ID, force_sign=-1)
    o, s, r = plain.reset(seed=5)[0], signed.reset(seed=5)[0], reversed_.reset(seed=5)[0]
    assert (s == o * np.array([-1, 1, -1, 1], np.float32)).all() and (r == o).all()
    for _ in range(5):
        o = plain.step(1)[0]
        s = signed.step(1)[0]
        r = reversed_.step(0)[0]  # action 0 pushes right when the force is reversed
        assert (
            s.tobytes() == (o * np.array([-1, 1, -1, 1], np.float32)).tobytes() and r.tobytes() == o.tobytes()
        )


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"force_sign": 0}, ValueError),
        ({"force_sign": True}, TypeError),
        ({"obs_signs": [1, 1, 1]}, ValueError),
        ({"obs_signs": [1, 1, 2, 1]}, ValueError),
        ({"obs_signs": "++++"}, TypeError),
        ({"obs_signs": 1}, TypeError),
    ],
)
def test_bad_signs_are_refused_by_env_batch_and_config(kwargs: dict[str, Any], error: type) -> None:
    with pytest.raises(error, match="CartPole"):
        gym.make(CARTPOLE_FAMILY_ID, **kwargs)
    with pytest.raises(error, match="CartPole"):
        CartPoleFamilyEpisodeBatch(2, **kwargs)
    cfg = parse_config(tiny_dict(env={"id": CARTPOLE_FAMILY_ID, "kwargs": kwargs}))
    with pytest.raises(ConfigError, match=r"hierarchy\.nodes\[1\]\.env\.kwargs"):
        build_graph(cfg)


def _mean_return(kwargs: dict[str, Any], w: np.ndarray, episodes: int = 100) -> float:
    batch = CartPoleFamilyEpisodeBatch(episodes, **kwargs)
    obs, total = batch.reset(list(range(episodes))), 0.0
    while batch.active.size:
        obs, rewards, _ = batch.step((obs @ w > 0).astype(np.int64))
        total += float(rewards.sum())
    return total / episodes


def test_members_split_signs_or_physics_and_need_different_policies() -> None:
    train, heldout = hard_training_members(), hard_heldout_members()
    assert len(train) >= 10 and len(heldout) >= 8 and not set(train) & set(heldout)
    train_signs = {
        (kw.get("force_sign", 1), tuple(kw.get("obs_signs", (1, 1, 1, 1)))) for kw in train.values()
    }
    for name, kw in train.items():  # one change of sign at most, physics inside the range
        changes = (kw.get("force_sign", 1) < 0) + sum(s < 0 for s in kw.get("obs_signs", ()))
        assert changes <= 1, name
        for key in set(kw) & set(CARTPOLE_PARAM_NAMES):
            low, high = HARD_TRAINING_RANGE[key]
            assert low <= kw[key] <= high, (name, key)
    for name, kw in heldout.items():  # an unseen sign combination or physics outside the range
        signs = (kw.get("force_sign", 1), tuple(kw.get("obs_signs", (1, 1, 1, 1))))
        outside = [
            k
            for k in set(kw) & set(CARTPOLE_PARAM_NAMES)
            if not (HARD_TRAINING_RANGE[k][0] <= kw[k] <= HARD_TRAINING_RANGE[k][1])
        ]
        assert signs not in train_signs or outside, name
    # Every member is solvable by one linear agent, but not by the same one.
    for name, kw in {**train, **heldout}.items():
        assert _mean_return(kw, np.array(effective_signs(kw)) * BASE) == 500.0, name
    fails = {name for name, kw in heldout.items() if _mean_return(kw, BASE) < 475}
    assert fails == {n for n, kw in heldout.items() if effective_signs(kw)[2:] != (1, 1)}
    assert len(fails) >= 5
    assert hard_member_env("mirror") == {"id": CARTPOLE_FAMILY_ID, "kwargs": heldout["mirror"]}
    train["flip-angle"]["obs_signs"][2] = 1
    assert hard_training_members()["flip-angle"]["obs_signs"] == [1, 1, -1, 1]  # a fresh copy each call
    with pytest.raises(KeyError, match="known: default"):
        hard_member_env("jupiter")


def test_effective_signs_name_the_task_up_to_the_mirror() -> None:
    assert effective_signs({}) == (1, 1, 1, 1)
    assert effective_signs({"force_sign": -1, "obs_signs": [-1, -1, -1, -1]}) == (1, 1, 1, 1)
    assert effective_signs({"force_sign": -1, "obs_signs": [1, 1, -1, 1]}) == (-1, -1, 1, -1)
    d = task_descriptor({"force_sign": -1, "obs_signs": [1, 1, -1, 1], "length": 0.5 * np.e})
    assert d.dtype == np.float32 and d.shape == (10,)
    np.testing.assert_allclose(d, [-1, 1, 1, -1, 1, 0, 0, 0, 1, 0], atol=1e-6)
