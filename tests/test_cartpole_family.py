"""CartPoleFamily-v0: CartPole-v1 with its physics as env kwargs, in gymnasium, the batch and a config.

Step-by-step bit identity of the batch with the gymnasium env is in ``tests/test_batched_envs.py``
(``NATIVE_CASES``); this file covers the registration, the kwargs' checks, the named variants and
a leaf that uses the family from YAML on both backends.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from conftest import CONFIGS, ROOT, meta_rows, tiny_dict
from gymnasium.envs.classic_control.cartpole import CartPoleEnv

from rein2_tiers.config import load_config, parse_config
from rein2_tiers.config.references import REFERENCE_SCORES
from rein2_tiers.config.schema import EnvConfig
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation.base import EvalJob
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.evaluation.vector import VectorBackend
from rein2_tiers.hierarchy import build_graph
from rein2_tiers.inner.batch import CartPoleFamilyEpisodeBatch, make_episode_batch
from rein2_tiers.inner.family import (
    CARTPOLE_FAMILY_ID,
    CartPoleFamilyEnv,
    cartpole_variant_env,
    cartpole_variants,
)
from rein2_tiers.inner.physics import CARTPOLE_PARAM_NAMES, CARTPOLE_V1
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.paper_values import solve_threshold
from rein2_tiers.run import train

PHYSICS = {"length": 0.8, "masspole": 0.2, "gravity": 12.0, "force_mag": 8.0}


def test_registered_like_cartpole_v1_with_physics_kwargs() -> None:
    env = gym.make(CARTPOLE_FAMILY_ID, **PHYSICS)
    cartpole = gym.make("CartPole-v1")
    assert isinstance(env.unwrapped, CartPoleEnv) and type(env.unwrapped) is CartPoleFamilyEnv
    assert env.spec is not None and cartpole.spec is not None
    assert env.spec.max_episode_steps == cartpole.spec.max_episode_steps == 500
    assert env.spec.reward_threshold == cartpole.spec.reward_threshold == 475.0
    assert env.observation_space == cartpole.observation_space
    assert env.action_space == cartpole.action_space
    u = env.unwrapped
    assert (u.length, u.masspole, u.gravity, u.force_mag, u.masscart) == (0.8, 0.2, 12.0, 8.0, 1.0)
    # The derived constants follow, computed as CartPoleEnv.__init__ computes its own.
    assert u.total_mass == 0.2 + 1.0 and u.polemass_length == 0.2 * 0.8
    assert u.tau == cartpole.unwrapped.tau and u.x_threshold == cartpole.unwrapped.x_threshold


def test_defaults_are_cartpole_v1s_constants() -> None:
    """If gymnasium ever changed CartPole's constants, the family's defaults must follow."""
    reference = CartPoleEnv()
    family = CartPoleFamilyEnv()
    for name in (*CARTPOLE_PARAM_NAMES, "total_mass", "polemass_length"):
        assert getattr(family, name) == getattr(reference, name) == getattr(CARTPOLE_V1, name), name


def test_module_prefixed_id_works_in_a_fresh_python() -> None:
    """``rein2_tiers:CartPoleFamily-v0`` needs no prior import of the package."""
    code = (
        "import sys, gymnasium as gym\n"
        "assert 'rein2_tiers' not in sys.modules\n"
        "env = gym.make('rein2_tiers:CartPoleFamily-v0', length=0.3)\n"
        "print(env.unwrapped.length, env.spec.max_episode_steps, 'torch' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["0.3", "500", "False"]


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"length": 0.0}, ValueError),
        ({"gravity": -9.8}, ValueError),
        ({"force_mag": float("inf")}, ValueError),
        ({"masspole": "0.2"}, TypeError),
        ({"masscart": True}, TypeError),
        ({"pole_length": 0.8}, TypeError),
    ],
)
def test_bad_physics_is_refused_by_env_batch_and_config(kwargs: dict[str, object], error: type) -> None:
    with pytest.raises(error):
        gym.make(CARTPOLE_FAMILY_ID, **kwargs)
    with pytest.raises(error):
        CartPoleFamilyEpisodeBatch(2, **kwargs)
    cfg = parse_config(tiny_dict(env={"id": CARTPOLE_FAMILY_ID, "kwargs": kwargs}))
    with pytest.raises(ConfigError, match=r"hierarchy\.nodes\[1\]\.env\.kwargs"):
        build_graph(cfg)


def test_variants_are_moderate_solvable_and_keep_cartpoles_references() -> None:
    """Every variant: known kwargs within +-50 %, makes in gymnasium, and random ~ CartPole's 22.

    A uniform-random policy's mean over 300 episodes moves only from 17 (short pole) to 28 (long
    pole), so the family shares CartPole's (22, 475) references; a hand-made balancing
    controller still reaches the 500-step limit on every variant.
    """
    variants = cartpole_variants()
    assert len(variants) >= 6 and variants["default"] == {}
    variants["long"]["length"] = 99.0
    assert cartpole_variants()["long"] == {"length": 0.75}  # a fresh copy each call
    assert REFERENCE_SCORES[CARTPOLE_FAMILY_ID] == REFERENCE_SCORES["CartPole-v1"]
    assert solve_threshold(CARTPOLE_FAMILY_ID) == solve_threshold("CartPole-v1") == 475.0
    rng = np.random.default_rng(0)
    for name, kwargs in cartpole_variants().items():
        assert set(kwargs) <= set(CARTPOLE_PARAM_NAMES), name
        for key, value in kwargs.items():
            assert 0.5 <= value / getattr(CARTPOLE_V1, key) <= 1.5, (name, key)
        gym.make(CARTPOLE_FAMILY_ID, **kwargs).close()
        assert cartpole_variant_env(name) == {"id": CARTPOLE_FAMILY_ID, "kwargs": kwargs}
        random_mean = _mean_return(kwargs, lambda obs: rng.integers(0, 2, len(obs)), 300)
        assert 15.0 <= random_mean <= 30.0, (name, random_mean)
        balanced = _mean_return(kwargs, lambda obs: 0.5 * obs[:, 1] + 10 * obs[:, 2] + 2 * obs[:, 3] > 0, 20)
        assert balanced == 500.0, (name, balanced)
    with pytest.raises(KeyError, match="known: default"):
        cartpole_variant_env("jupiter")


def _mean_return(
    kwargs: dict[str, float], policy: Callable[[np.ndarray], np.ndarray], episodes: int
) -> float:
    """Mean return of ``policy`` (observations -> actions) on the native batch."""
    batch = CartPoleFamilyEpisodeBatch(episodes, **kwargs)
    obs, total = batch.reset(list(range(episodes))), 0.0
    while batch.active.size:
        obs, rewards, _ = batch.step(np.asarray(policy(obs), dtype=np.int64))
        total += float(rewards.sum())
    return total / episodes


def test_yaml_leaf_uses_the_native_batch_and_both_backends_agree(tmp_path: Path) -> None:
    cfg = load_config(CONFIGS / "tiny_cartpole_family.yaml")
    leaf = cfg.hierarchy.nodes[1].env
    assert leaf is not None and leaf == EnvConfig(id=CARTPOLE_FAMILY_ID, kwargs={"length": 0.75})
    build_graph(cfg)  # validates the env, its kwargs and (for normalize) its references
    spec = MLPSpec(((4, 16), (16, 2)), "relu", "argmax", (), ())
    rng = np.random.default_rng(3)
    jobs = [
        EvalJob(leaf, spec, rng.normal(0, 1, spec.n_weights).astype(np.float32), (1, 2, 3), f"a{i}")
        for i in range(4)
    ]
    vector = VectorBackend()
    got = vector.evaluate(jobs)
    want = SerialBackend().evaluate(jobs)
    assert [type(b) for b in vector._batches.values()] == [CartPoleFamilyEpisodeBatch]
    assert vector._batches[next(iter(vector._batches))].params.length == 0.75  # type: ignore[attr-defined]
    for g, w in zip(got, want, strict=True):
        assert g.returns.tobytes() == w.returns.tobytes() and g.steps == w.steps
    # The physics matter: the same agents score differently on CartPole-v1.
    plain = SerialBackend().evaluate(
        [EvalJob(EnvConfig(id="CartPole-v1"), j.spec, j.weights, j.seeds) for j in jobs]
    )
    assert [p.returns.tolist() for p in plain] != [w.returns.tolist() for w in want]
    assert type(make_episode_batch(leaf.id, leaf.kwargs, 2)) is CartPoleFamilyEpisodeBatch


def test_two_tier_run_on_a_variant_trains_and_backends_agree(tmp_path: Path) -> None:
    env = cartpole_variant_env("short")
    runs = {}
    for backend in ("vector", "serial"):
        raw = tiny_dict(env=env, backend=backend)
        raw["train"] = {**raw["train"], "meta_steps": 8, "checkpoint_every": 8}
        runs[backend] = train(parse_config(raw), out_dir=tmp_path / backend)
    rows = {b: meta_rows(r.run_dir) for b, r in runs.items()}
    assert [int(r["meta_step"]) for r in rows["vector"]] == list(range(1, 9))
    strip = lambda rs: [{k: v for k, v in r.items() if not k.startswith("time")} for r in rs]  # noqa: E731
    assert strip(rows["vector"]) == strip(rows["serial"])
    leaves = {b: r.leaves["inner"] for b, r in runs.items()}
    assert leaves["vector"].env_id == CARTPOLE_FAMILY_ID
    assert (leaves["vector"].mean, leaves["vector"].std) == (leaves["serial"].mean, leaves["serial"].std)
