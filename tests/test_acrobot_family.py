"""AcrobotFamily-v0: Acrobot-v1 with its physics and signs as env kwargs, a second hard family.

Bit identity step by step (the batch against ``gymnasium.make``, states included, every member
among the cases), the kwargs' checks (env, batch and config), the named training / held-out
members (disjoint sign combinations or physics; each solved by its own sign-adjusted controller,
the default member's solver failing held-out ones) and the mirror symmetry that names the task.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from conftest import bench_script, tiny_dict
from gymnasium.envs.classic_control.acrobot import AcrobotEnv
from test_batched_envs import SEEDS, assert_same_episodes, make_policy

import rein2_tiers  # noqa: F401  (registers AcrobotFamily-v0)
from rein2_tiers.config import parse_config
from rein2_tiers.config.references import REFERENCE_SCORES
from rein2_tiers.errors import ConfigError
from rein2_tiers.hierarchy import build_graph
from rein2_tiers.inner.acrobot_family import (
    ACROBOT_FAMILY_ID,
    ACROBOT_TRAINING_RANGE,
    MIRROR_SIGNS,
    AcrobotFamilyEnv,
    acrobot_descriptor,
    acrobot_effective_signs,
    acrobot_heldout_members,
    acrobot_member_env,
    acrobot_training_members,
)
from rein2_tiers.inner.acrobot_physics import ACROBOT_ENV_ATTRS, ACROBOT_PARAM_NAMES, ACROBOT_V1
from rein2_tiers.inner.batch import (
    AcrobotEpisodeBatch,
    AcrobotFamilyEpisodeBatch,
    lowest_return,
    make_episode_batch,
)
from rein2_tiers.paper_values import solve_threshold

# benchmarks/acrobot_controller.py's linear swing-up controller for Acrobot-v1 (torque +1 when
# w . obs + b > 0, else -1; ~ -86 over 100 episodes), with a member's effective signs or without.
ACRO = bench_script("acrobot_controller")
ALL_MEMBERS = {**acrobot_training_members(), **acrobot_heldout_members()}


def controller(signs: Any = (1,) * 6) -> Any:
    return ACRO.controller(ACRO.BASE, signs)


def _signed_policy(kwargs: dict[str, Any], explore: float) -> Any:
    """``make_policy``'s random table mixed with the member's own controller: varied, short episodes."""
    table = make_policy("Acrobot-v1", len(SEEDS), None)
    coin = np.random.default_rng(7).random((1000, len(SEEDS)))
    act = controller(acrobot_effective_signs(kwargs))
    return lambda obs, t, idx: np.where(coin[t, idx] < explore, table(obs, t, idx), act(obs))


N_SEEDS = 2  # of test_batched_envs.SEEDS: a gymnasium Acrobot step costs ~0.1-0.4 ms
CASES = [  # (kwargs, explore, seeds)
    ({"torque_sign": -1, "max_episode_steps": 120}, None, N_SEEDS),  # random actions: truncation
    ({"obs_signs": (1, -1, 1, -1, -1, -1), "torque_sign": -1.0}, 0.3, N_SEEDS),  # floats equal to +-1
    (
        {"link_length_1": 1.3, "link_mass_1": 0.6, "link_mass_2": 1.7, "link_com_pos_1": 0.37}
        | {"link_com_pos_2": 0.61, "link_moi": 0.83, "max_episode_steps": 150},
        0.5,
        N_SEEDS,
    ),
    *[(kw, 0.2, 1) for kw in ALL_MEMBERS.values()],
]


@pytest.mark.parametrize(("kwargs", "explore", "seeds"), CASES)
def test_batch_matches_gymnasium_step_by_step(
    kwargs: dict[str, Any], explore: float | None, seeds: int
) -> None:
    batch = make_episode_batch(ACROBOT_FAMILY_ID, kwargs, seeds)
    assert isinstance(batch, AcrobotFamilyEpisodeBatch)
    assert batch.observation_space == gym.make(ACROBOT_FAMILY_ID, **kwargs).observation_space
    policy = (
        make_policy("Acrobot-v1", len(SEEDS), None) if explore is None else _signed_policy(kwargs, explore)
    )
    lengths = assert_same_episodes(ACROBOT_FAMILY_ID, kwargs, batch, policy, compare_states=True)
    assert explore is not None or lengths == [120] * seeds


def test_default_member_is_acrobot_v1_bit_for_bit() -> None:
    policy = _signed_policy({}, 0.3)
    assert_same_episodes("Acrobot-v1", {}, AcrobotFamilyEpisodeBatch(N_SEEDS), policy, compare_states=True)
    assert_same_episodes(ACROBOT_FAMILY_ID, {}, AcrobotEpisodeBatch(N_SEEDS), policy, compare_states=True)


def test_registered_like_acrobot_v1_with_physics_kwargs() -> None:
    physics = {"link_length_1": 1.2, "link_mass_2": 0.7, "link_moi": 2}
    env, acrobot = gym.make(ACROBOT_FAMILY_ID, **physics), gym.make("Acrobot-v1")
    assert type(env.unwrapped) is AcrobotFamilyEnv and isinstance(env.unwrapped, AcrobotEnv)
    assert env.spec is not None and acrobot.spec is not None
    assert env.spec.max_episode_steps == acrobot.spec.max_episode_steps == 500
    assert env.spec.reward_threshold == acrobot.spec.reward_threshold == -100.0
    assert env.observation_space == acrobot.observation_space and env.action_space == acrobot.action_space
    u = env.unwrapped
    assert (u.LINK_LENGTH_1, u.LINK_MASS_2, u.LINK_MOI, u.LINK_MASS_1) == (1.2, 0.7, 2.0, 1.0)
    for name, attr in ACROBOT_ENV_ATTRS.items():  # the defaults follow gymnasium's class constants
        assert getattr(AcrobotFamilyEnv(), attr) == getattr(AcrobotEnv, attr) == getattr(ACROBOT_V1, name)
    assert REFERENCE_SCORES[ACROBOT_FAMILY_ID] == REFERENCE_SCORES["Acrobot-v1"]
    assert solve_threshold(ACROBOT_FAMILY_ID) == -100.0
    assert (
        lowest_return(ACROBOT_FAMILY_ID, {}) == -500
        and lowest_return(ACROBOT_FAMILY_ID, {"max_episode_steps": 9}) == -9
    )


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"torque_sign": 0}, ValueError),
        ({"torque_sign": True}, TypeError),
        ({"obs_signs": [1, 1, 1, 1]}, ValueError),
        ({"obs_signs": [1, 1, 2, 1, 1, 1]}, ValueError),
        ({"obs_signs": "++++++"}, TypeError),
        ({"link_moi": 0}, ValueError),
        ({"link_mass_2": "heavy"}, TypeError),
        ({"link_com_pos_1": float("nan")}, ValueError),
    ],
)
def test_bad_kwargs_are_refused_by_env_batch_and_config(kwargs: dict[str, Any], error: type) -> None:
    with pytest.raises(error, match=r"^Acrobot (torque_sign|obs_signs|link_)"):
        gym.make(ACROBOT_FAMILY_ID, **kwargs)
    with pytest.raises(error, match=r"^Acrobot (torque_sign|obs_signs|link_)"):
        AcrobotFamilyEpisodeBatch(2, **kwargs)
    cfg = parse_config(tiny_dict(env={"id": ACROBOT_FAMILY_ID, "kwargs": kwargs}))
    with pytest.raises(ConfigError, match=r"hierarchy\.nodes\[1\]\.env\.kwargs"):
        build_graph(cfg)


def _mean_return(kwargs: dict[str, Any], act: Any, episodes: int = 100) -> float:
    """The mean return of ``episodes`` seeded episodes (seeds 0, 1, ...) through the batch."""
    return float(ACRO.mean_return(kwargs, act, episodes))


def test_members_split_signs_or_physics_and_need_different_policies() -> None:
    train, heldout = acrobot_training_members(), acrobot_heldout_members()
    assert len(train) >= 10 and len(heldout) >= 8 and not set(train) & set(heldout)
    assert all(name.startswith("acro-") for name in ALL_MEMBERS)

    def signs(kw: dict[str, Any]) -> tuple[int, tuple[int, ...]]:
        return kw.get("torque_sign", 1), tuple(kw.get("obs_signs", (1,) * 6))

    def outside(kw: dict[str, Any]) -> list[str]:
        range_ = ACROBOT_TRAINING_RANGE
        return [k for k in set(kw) & set(ACROBOT_PARAM_NAMES) if not range_[k][0] <= kw[k] <= range_[k][1]]

    for name, kw in train.items():  # one change of sign at most, physics inside the range
        assert (signs(kw)[0] < 0) + sum(s < 0 for s in signs(kw)[1]) <= 1 and not outside(kw), name
    train_signs = {signs(kw) for kw in train.values()}
    for name, kw in heldout.items():  # an unseen sign combination or physics outside the range
        assert signs(kw) not in train_signs or outside(kw), name
    # Every member is solved by its own sign-adjusted controller, over 100 episodes ...
    # (Members that differ only in obs_signs play bit-identical episodes under their own controllers,
    # (w * e) . (e * x) being w . x exactly, so one run per torque sign and physics serves them all.)
    own: dict[str, float] = {}
    for name, kw in ALL_MEMBERS.items():
        key = repr({k: v for k, v in kw.items() if k != "obs_signs"})
        own[key] = own[key] if key in own else _mean_return(kw, controller(acrobot_effective_signs(kw)))
        assert own[key] >= -100, name
    # ... but the default member's solver fails held-out members: it never reaches the goal on those
    # whose dtheta2 sign differs, and scores below -100 on at least two others. Capped at 150 steps
    # (for time): a return is -min(goal step, limit), so a mean below -100 at 150 is below at 500.
    capped = {n: {**kw, "max_episode_steps": 150} for n, kw in heldout.items()}
    default = {name: _mean_return(kw, controller(), 20) for name, kw in capped.items()}
    flipped = {n for n, kw in heldout.items() if acrobot_effective_signs(kw)[5] < 0}
    assert len(flipped) >= 3 and all(default[n] == -150 for n in flipped)
    assert len({n for n, score in default.items() if score < -100}) >= len(flipped) + 2
    assert acrobot_member_env("acro-mirror") == {"id": ACROBOT_FAMILY_ID, "kwargs": heldout["acro-mirror"]}
    train["acro-flip-spin2"]["obs_signs"][5] = 1
    assert acrobot_training_members()["acro-flip-spin2"]["obs_signs"][5] == -1  # a fresh copy each call
    with pytest.raises(KeyError, match="known: acro-default"):
        acrobot_member_env("default")


def test_mirror_maps_the_reversed_torque_onto_the_normal_one() -> None:
    """Negated state + reversed torque = the same motion, negated (to rounding); the observation's
    sines and velocities flip, so ``(-1, obs_signs)`` is the task ``(+1, obs_signs * MIRROR_SIGNS)``."""
    plain, reversed_ = AcrobotFamilyEnv(), AcrobotFamilyEnv(torque_sign=-1)
    plain.reset(seed=3)
    reversed_.reset(seed=4)
    start = np.array([0.3, -1.2, 0.8, -2.0])
    plain.state, reversed_.state = start.copy(), -start
    for action in np.random.default_rng(0).integers(0, 3, size=20):
        obs = plain.step(int(action))[0]
        mirrored = reversed_.step(int(action))[0]
        np.testing.assert_allclose(reversed_.state, -plain.state, rtol=0, atol=1e-9)
        np.testing.assert_allclose(mirrored, obs * np.array(MIRROR_SIGNS, np.float32), atol=1e-6)
    assert acrobot_effective_signs({}) == (1,) * 6
    assert acrobot_effective_signs({"torque_sign": -1}) == MIRROR_SIGNS
    assert acrobot_effective_signs({"torque_sign": -1, "obs_signs": list(MIRROR_SIGNS)}) == (1,) * 6
    # The mirror member is Acrobot-v1 by symmetry: Acrobot-v1's controller solves it unchanged.
    assert _mean_return(acrobot_heldout_members()["acro-mirror"], controller(), 30) >= -100


def test_descriptor_is_signs_then_log_physics() -> None:
    d = acrobot_descriptor({"torque_sign": -1, "obs_signs": [1, 1, 1, 1, -1, 1], "link_moi": np.e})
    assert d.dtype == np.float32 and d.shape == (13,)
    np.testing.assert_allclose(d, [-1, 1, 1, 1, 1, -1, 1, 0, 0, 0, 0, 0, 1], atol=1e-6)
    assert {tuple(acrobot_descriptor(kw)) for kw in ALL_MEMBERS.values()}.__len__() == len(ALL_MEMBERS)
