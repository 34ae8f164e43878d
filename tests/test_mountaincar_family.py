"""MountainCarFamily-v0: MountainCar-v0 with its physics and signs as env kwargs, a third family.

Bit identity of the batch and ``gymnasium.make`` (every member, many seeds, states included),
the env checkers of gymnasium and SB3, the kwargs' checks (env, batch and config), the named
training / held-out members (each held-out one solved by a hand-written controller adapted with
its signs), the descriptor and the family lookup, and a tiny race on a held-out member.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from conftest import tiny_dict
from gymnasium.envs.classic_control.mountain_car import MountainCarEnv
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from test_batched_envs import SEEDS, assert_same_episodes, make_policy

import rein2_tiers  # noqa: F401  (registers MountainCarFamily-v0)
from rein2_tiers.cli import main as rein2
from rein2_tiers.config import parse_config
from rein2_tiers.config.references import REFERENCE_SCORES
from rein2_tiers.errors import ConfigError
from rein2_tiers.hierarchy import build_graph
from rein2_tiers.inner.batch import (
    MountainCarEpisodeBatch,
    MountainCarFamilyEpisodeBatch,
    lowest_return,
    make_episode_batch,
)
from rein2_tiers.inner.context import context_size, descriptor, probe
from rein2_tiers.inner.families import FAMILIES, family_of, resolve_member
from rein2_tiers.inner.mountaincar_family import (
    MOUNTAINCAR_FAMILY_ID,
    MOUNTAINCAR_TRAINING_RANGE,
    MountainCarFamilyEnv,
    mountaincar_descriptor,
    mountaincar_heldout_members,
    mountaincar_member_env,
    mountaincar_signs,
    mountaincar_training_members,
)
from rein2_tiers.inner.physics import MOUNTAINCAR_PARAM_NAMES
from rein2_tiers.race.task import BASE_ENV, named_members, resolve_task

TRAIN, HELDOUT = mountaincar_training_members(), mountaincar_heldout_members()
ALL_MEMBERS = {**TRAIN, **HELDOUT}


def controller(signs: tuple[int, ...] = (1, 1, 1)) -> Any:
    """Push along the velocity (tilted a little by the position); from rest, push left unless the
    car starts left of -0.48. ~ -105.7 on MountainCar-v0 over seeds 0-99. ``signs`` =
    ``(action_sign, position sign, velocity sign)`` undo the member's transforms."""
    action_sign, position_sign, velocity_sign = signs

    def act(obs: np.ndarray) -> np.ndarray:
        position = obs[:, 0].astype(np.float64)
        position = position if position_sign > 0 else -1.0 - position  # the flip about -0.5, undone
        velocity = obs[:, 1].astype(np.float64) * velocity_sign
        right = np.where(velocity == 0, position < -0.48, velocity - 0.004 * (position + 0.5) > 0)
        push = np.where(right, 2, 0)
        return push if action_sign > 0 else 2 - push

    return act


def mean_return(kwargs: dict[str, Any], act: Any, episodes: int = 100) -> float:
    """The mean return of ``episodes`` seeded episodes (seeds 0, 1, ...) through the batch."""
    batch = make_episode_batch(MOUNTAINCAR_FAMILY_ID, kwargs, episodes)
    obs, total = batch.reset(list(range(episodes))), np.zeros(episodes)
    while batch.active.size:
        idx = batch.active
        obs, reward, _ = batch.step(act(obs))
        total[idx] += reward
    return float(total.mean())


def _mixed_policy(kwargs: dict[str, Any], explore: float) -> Any:
    """``make_policy``'s random table mixed with the member's own controller: varied episode ends."""
    table = make_policy("MountainCar-v0", len(SEEDS), None)
    coin = np.random.default_rng(7).random((1000, len(SEEDS)))
    act = controller(mountaincar_signs(kwargs))
    return lambda obs, t, idx: np.where(coin[t, idx] < explore, table(obs, t, idx), act(obs))


CASES = [
    ({"action_sign": -1, "max_episode_steps": 120}, None),  # random actions: truncation
    ({"obs_signs": (-1, -1), "action_sign": -1.0, "force": 2e-3, "gravity": 0.003}, 0.3),  # +-1 floats
    *[(kw, 0.2) for kw in ALL_MEMBERS.values()],
]


@pytest.mark.parametrize(("kwargs", "explore"), CASES)
def test_batch_matches_gymnasium_step_by_step(kwargs: dict[str, Any], explore: float | None) -> None:
    batch = make_episode_batch(MOUNTAINCAR_FAMILY_ID, kwargs, len(SEEDS))
    assert isinstance(batch, MountainCarFamilyEpisodeBatch)
    env = gym.make(MOUNTAINCAR_FAMILY_ID, **kwargs)
    assert batch.observation_space == env.observation_space
    policy = (
        make_policy("MountainCar-v0", len(SEEDS), None) if explore is None else _mixed_policy(kwargs, explore)
    )
    lengths = assert_same_episodes(MOUNTAINCAR_FAMILY_ID, kwargs, batch, policy, compare_states=True)
    assert explore is not None or lengths == [120] * len(SEEDS)


@pytest.mark.parametrize(
    "name", ["mc-default", "mc-reversed", "mc-flip-both", "mc-reversed-flip-both-very-light"]
)
def test_returns_and_observations_match_over_many_seeds(name: str) -> None:
    """40 seeds of the member's own controller: the same returns and observation streams."""
    kwargs, seeds = ALL_MEMBERS[name], list(range(100, 140))
    act = controller(mountaincar_signs(kwargs))
    batch = make_episode_batch(MOUNTAINCAR_FAMILY_ID, kwargs, len(seeds))
    obs = batch.reset(seeds)
    got_obs: list[list[np.ndarray]] = [[o] for o in obs]
    got = np.zeros(len(seeds))
    while batch.active.size:
        idx = batch.active
        obs, reward, _ = batch.step(act(obs))
        got[idx] += reward
        for k, i in enumerate(batch.active):
            got_obs[i].append(obs[k])
    env = gym.make(MOUNTAINCAR_FAMILY_ID, **kwargs)
    for i, seed in enumerate(seeds):
        o, _ = env.reset(seed=seed)
        stream, total, done = [o], 0.0, False
        while not done:
            o, reward, terminated, truncated, _ = env.step(int(act(o[None])[0]))
            total += float(reward)
            done = terminated or truncated
            if not done:
                stream.append(o)
            assert env.observation_space.contains(o)
        assert total == got[i], seed
        np.testing.assert_array_equal(np.stack(got_obs[i]), np.stack(stream))
        assert np.stack(stream).tobytes() == np.stack(got_obs[i]).tobytes()


def test_default_member_is_mountaincar_v0_bit_for_bit() -> None:
    policy = _mixed_policy({}, 0.3)
    assert_same_episodes(
        "MountainCar-v0", {}, MountainCarFamilyEpisodeBatch(len(SEEDS)), policy, compare_states=True
    )
    assert_same_episodes(
        MOUNTAINCAR_FAMILY_ID, {}, MountainCarEpisodeBatch(len(SEEDS)), policy, compare_states=True
    )


def test_registered_like_mountaincar_v0_with_physics_kwargs() -> None:
    env, plain = gym.make(MOUNTAINCAR_FAMILY_ID, force=0.0013, gravity=0.002), gym.make("MountainCar-v0")
    assert type(env.unwrapped) is MountainCarFamilyEnv and isinstance(env.unwrapped, MountainCarEnv)
    assert env.spec is not None and plain.spec is not None
    assert env.spec.max_episode_steps == plain.spec.max_episode_steps == 200
    assert env.spec.reward_threshold == plain.spec.reward_threshold == -110.0
    assert env.observation_space == plain.observation_space and env.action_space == plain.action_space
    assert (env.unwrapped.force, env.unwrapped.gravity) == (0.0013, 0.002)
    default = MountainCarFamilyEnv()
    assert (default.force, default.gravity) == (MountainCarEnv().force, MountainCarEnv().gravity)
    assert gym.make(f"rein2_tiers:{MOUNTAINCAR_FAMILY_ID}").spec.max_episode_steps == 200  # type: ignore[union-attr]
    assert REFERENCE_SCORES[MOUNTAINCAR_FAMILY_ID] == REFERENCE_SCORES["MountainCar-v0"]
    assert lowest_return(MOUNTAINCAR_FAMILY_ID, {}) == -200
    # The flipped position is -1 - position: the track [-1.2, 0.6] reads [-1.6, 0.2].
    flipped = gym.make(MOUNTAINCAR_FAMILY_ID, obs_signs=[-1, -1]).observation_space
    assert isinstance(flipped, gym.spaces.Box)
    np.testing.assert_allclose(flipped.low, [-1.6, -0.07], rtol=1e-6)
    np.testing.assert_allclose(flipped.high, [0.2, 0.07], rtol=1e-6)


def test_the_transforms_are_what_the_docstring_says() -> None:
    plain, swapped = MountainCarFamilyEnv(), MountainCarFamilyEnv(action_sign=-1, obs_signs=[-1, -1])
    a, _ = plain.reset(seed=5)
    b, _ = swapped.reset(seed=5)
    assert np.float32(-1.0 - np.float64(plain.state[0])) == b[0] and b[1] == -a[1]
    for action in (0, 1, 2, 2, 0, 1):
        a = plain.step(action)[0]
        b = swapped.step(2 - action)[0]  # the swapped pushes, undone
        np.testing.assert_array_equal(plain.state, swapped.state)
        assert b[0] == np.float32(-1.0 - np.float64(plain.state[0])) and b[1] == -a[1]


@pytest.mark.parametrize("name", ["mc-default", "mc-reversed", "mc-flip-position", "mc-flip-both"])
def test_gymnasium_and_sb3_env_checkers_pass(name: str) -> None:
    gym_check_env(MountainCarFamilyEnv(**ALL_MEMBERS[name]), skip_render_check=True)
    sb3_check_env(MountainCarFamilyEnv(**ALL_MEMBERS[name]), warn=True)


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"action_sign": 0}, ValueError),
        ({"action_sign": True}, TypeError),
        ({"obs_signs": [1, 1, 1]}, ValueError),
        ({"obs_signs": [1, 2]}, ValueError),
        ({"obs_signs": "+-"}, TypeError),
        ({"force": 0}, ValueError),
        ({"force": -0.001}, ValueError),
        ({"force": 0.5}, ValueError),  # outside a factor 10 of MountainCar-v0's
        ({"gravity": float("inf")}, ValueError),
        ({"gravity": "strong"}, TypeError),
    ],
)
def test_bad_kwargs_are_refused_by_env_batch_and_config(kwargs: dict[str, Any], error: type) -> None:
    with pytest.raises(error, match=r"^MountainCar (action_sign|obs_signs|force|gravity)"):
        gym.make(MOUNTAINCAR_FAMILY_ID, **kwargs)
    with pytest.raises(error, match=r"^MountainCar (action_sign|obs_signs|force|gravity)"):
        MountainCarFamilyEpisodeBatch(2, **kwargs)
    cfg = parse_config(tiny_dict(env={"id": MOUNTAINCAR_FAMILY_ID, "kwargs": kwargs}))
    with pytest.raises(ConfigError, match=r"hierarchy\.nodes\[1\]\.env\.kwargs"):
        build_graph(cfg)
    with pytest.raises(TypeError):
        MountainCarFamilyEpisodeBatch(2, mass=1.0)


def test_members_split_changes_and_the_heldout_ones_are_solvable() -> None:
    assert 8 <= len(TRAIN) <= 12 and len(HELDOUT) >= 6 and not set(TRAIN) & set(HELDOUT)
    assert all(name.startswith("mc-") for name in ALL_MEMBERS)

    def changes(kw: dict[str, Any]) -> int:
        return sum(s < 0 for s in mountaincar_signs(kw)) + len(set(kw) & set(MOUNTAINCAR_PARAM_NAMES))

    def outside(kw: dict[str, Any]) -> list[str]:
        rng = MOUNTAINCAR_TRAINING_RANGE
        return [k for k in set(kw) & set(MOUNTAINCAR_PARAM_NAMES) if not rng[k][0] <= kw[k] <= rng[k][1]]

    for name, kw in TRAIN.items():  # one change at most, physics inside the range
        assert changes(kw) <= 1 and not outside(kw), name
    train_signs = {mountaincar_signs(kw) for kw in TRAIN.values()}
    for name, kw in HELDOUT.items():  # an unseen combination or physics outside the range
        assert mountaincar_signs(kw) not in train_signs or outside(kw) or changes(kw) >= 2, name
        assert mean_return(kw, controller(mountaincar_signs(kw))) >= -110, name
    # The unadapted controller fails the members whose pushes are swapped alone (it never gets up).
    assert mean_return(HELDOUT["mc-reversed-strong"], controller(), 20) == -200
    assert mountaincar_member_env("mc-flip-both") == {
        "id": MOUNTAINCAR_FAMILY_ID,
        "kwargs": HELDOUT["mc-flip-both"],
    }
    mine = mountaincar_training_members()
    mine["mc-flip-velocity"]["obs_signs"][1] = 1
    assert mountaincar_training_members()["mc-flip-velocity"]["obs_signs"][1] == -1  # a fresh copy
    with pytest.raises(KeyError, match="known: mc-default"):
        mountaincar_member_env("default")


def test_descriptor_family_lookup_and_probe() -> None:
    d = mountaincar_descriptor({"action_sign": -1, "obs_signs": [1, -1], "gravity": 0.0025 * np.e})
    assert d.dtype == np.float32 and d.shape == (5,)
    np.testing.assert_allclose(d, [-1, 1, -1, 0, 1], atol=1e-6)
    assert len({tuple(mountaincar_descriptor(kw)) for kw in ALL_MEMBERS.values()}) == len(ALL_MEMBERS)
    family = family_of(f"rein2_tiers:{MOUNTAINCAR_FAMILY_ID}")
    assert family is FAMILIES[MOUNTAINCAR_FAMILY_ID] and family.threshold == -110.0
    assert family.descriptor_size == context_size("descriptor", MOUNTAINCAR_FAMILY_ID) == 5
    assert descriptor({"force": 0.0012}, MOUNTAINCAR_FAMILY_ID).shape == (5,)
    assert resolve_member(family, "mc-reversed", "x") == {"action_sign": -1}
    with pytest.raises(ConfigError, match="goal_velocity"):
        resolve_member(family, {"goal_velocity": 0.1}, "x")
    assert family.screen_cut == 111 and BASE_ENV[MOUNTAINCAR_FAMILY_ID] == "MountainCar-v0"
    # The probe: push right then left; a velocity flip multiplies that dimension's change exactly.
    base, steps = probe(MOUNTAINCAR_FAMILY_ID, {}, seed=3)
    assert base.shape == (4,) == (context_size("probe", MOUNTAINCAR_FAMILY_ID),) and steps == 10
    flipped, _ = probe(MOUNTAINCAR_FAMILY_ID, {"obs_signs": [1, -1]}, seed=3)
    np.testing.assert_array_equal(flipped, base * np.array([1, -1, 1, -1], np.float32))
    assert base[1] > 0 > base[3]  # the velocity rises under the right push, falls under the left
    reversed_, _ = probe(MOUNTAINCAR_FAMILY_ID, {"action_sign": -1}, seed=3)
    assert reversed_[1] < 0 < reversed_[3]
    # Every member is reachable by name through the race's merged table, under this family.
    members = named_members()
    assert all(members[name][0] == MOUNTAINCAR_FAMILY_ID for name in ALL_MEMBERS)
    task = resolve_task(MOUNTAINCAR_FAMILY_ID, {"action_sign": -1})
    assert task.threshold == -110.0 and task.zoo_env == "MountainCar-v0"


def test_a_tiny_race_on_a_heldout_member(tmp_path: Path) -> None:
    data = tiny_dict(env={"id": MOUNTAINCAR_FAMILY_ID})
    config = tmp_path / "mc_tiny.yaml"
    config.write_text(json.dumps(data))  # JSON is YAML
    argv = ["race", "--env", "mc-flip-both", "--contestants", f"rein2:{config}", "--seeds", "0"]
    assert rein2([*argv, "--budget", "2000", "--every", "1000", "--out", str(tmp_path / "o")]) == 0
    result = json.loads((tmp_path / "o" / "mc-flip-both" / "rein2_mc_tiny_seed0.json").read_text())
    assert result["env_id"] == MOUNTAINCAR_FAMILY_ID and result["member"] == "mc-flip-both"
    assert result["threshold"] == -110.0 and result["kwargs"] == HELDOUT["mc-flip-both"]
    assert result["env_steps_used"] >= 2000 or result["confirmed_env_steps"] is not None


def test_the_two_missed_members_probe_like_single_flips_from_farthest_away() -> None:
    """docs/record/families.md: each held-out member has a training member's probe signs; the two the
    probe top misses lie farthest (seeds 700-705, mean |feature difference|)."""
    from rein2_tiers.inner.context import probe
    from rein2_tiers.inner.mountaincar_family import mountaincar_heldout_members, mountaincar_training_members

    env, seeds = "MountainCarFamily-v0", range(700, 706)
    training, heldout = mountaincar_training_members(), mountaincar_heldout_members()
    features = {
        n: np.array([probe(env, kw, s, 5)[0] for s in seeds]) for n, kw in {**training, **heldout}.items()
    }
    nearest = {}
    for name in heldout:
        distance = {t: float(np.abs(features[name] - features[t]).mean()) for t in training}
        closest = min(distance, key=distance.__getitem__)
        assert np.array_equal(
            np.sign(features[name][:, :2]), np.sign(features[closest][:, :2])
        )  # the pushes right
        nearest[name] = (closest, round(distance[closest], 3))
    assert nearest["mc-flip-both"] == ("mc-reversed", 0.792)
    assert nearest["mc-reversed-flip-velocity"] == ("mc-flip-position", 0.792)
    solved = [d for n, (_, d) in nearest.items() if n not in ("mc-flip-both", "mc-reversed-flip-velocity")]
    assert min(solved) == 0.201 and max(solved) == 0.676
