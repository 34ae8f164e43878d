"""OuterVecEnv: n copies of an outer env, one backend call per step, equal to n separate envs."""

from __future__ import annotations

import csv
import itertools
from collections.abc import Sequence

import numpy as np
import pytest
from conftest import CountingBackend, replayed_mean, tiny_dict
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv

from rein2_tiers.config import parse_config
from rein2_tiers.config.schema import EnvConfig
from rein2_tiers.envs.outer_vec import OuterVecEnv
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation.base import EvalJob, EvalResult
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.evaluation.vector import VectorBackend
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.run import train
from rein2_tiers.training.tracker import BestTracker
from rein2_tiers.wiring import build_system

N_ENVS = 3


def _outer(backend=None, **outer):  # type: ignore[no-untyped-def]
    data = tiny_dict()
    data["hierarchy"]["nodes"][0]["outer"].update(outer)
    return build_system(parse_config(data), backend).outer_envs["meta"]


def _actions(env, steps: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    return (
        np.random.default_rng(0).uniform(-1, 1, (steps, N_ENVS, *env.action_space.shape)).astype(np.float32)
    )


def test_vec_env_conventions() -> None:
    """What SB3 expects of a VecEnv: shapes, dtypes, spaces, auto-reset with terminal_observation."""
    backend = CountingBackend(VectorBackend())
    venv = OuterVecEnv.copies(_outer(backend, horizon=2), N_ENVS)
    venv.seed(5)
    obs = venv.reset()
    assert obs.shape == (N_ENVS, *venv.observation_space.shape) and obs.dtype == np.float32
    assert all(venv.observation_space.contains(o) for o in obs)
    for t, actions in enumerate(_actions(venv, 4)):
        obs, rewards, dones, infos = venv.step(actions)
        assert obs.shape[0] == rewards.shape[0] == dones.shape[0] == len(infos) == N_ENVS
        assert rewards.dtype == np.float32 and dones.dtype == bool
        assert all(venv.observation_space.contains(o) for o in obs)
        assert dones.all() == (t % 2 == 1)  # horizon 2
        if dones.all():
            assert all(i["TimeLimit.truncated"] and "terminal_observation" in i for i in infos)
            assert not obs.any()  # freshly reset: s_0 = 0
    assert backend.calls == [N_ENVS] * 4  # one call per step, with every copy's agent
    assert venv.get_attr("node") == ["meta"] * N_ENVS and venv.env_is_wrapped(DummyVecEnv) == [False] * N_ENVS


def test_equals_separate_outer_envs_with_the_same_actions_and_seeds() -> None:
    venv = OuterVecEnv.copies(_outer(horizon=3), N_ENVS)
    separate = [_outer(SerialBackend(), horizon=3) for _ in range(N_ENVS)]
    venv.seed(11)
    venv.reset()
    for i, env in enumerate(separate):
        env.reset(seed=11 + i)
    for actions in _actions(venv, 7):  # crosses two auto-resets
        obs, rewards, dones, infos = venv.step(actions)
        for i, env in enumerate(separate):
            o, r, _, trunc, info = env.step(actions[i])
            if trunc:
                np.testing.assert_array_equal(infos[i]["terminal_observation"], o)
                o, _ = env.reset()
            np.testing.assert_array_equal(obs[i], o)
            assert rewards[i] == np.float32(r) and dones[i] == trunc
            assert infos[i]["scores"] == info["scores"] and infos[i]["inner_steps"] == info["inner_steps"]
            np.testing.assert_array_equal(infos[i]["generated"]["inner"], info["generated"]["inner"])


def test_copies_share_subsets_but_own_their_weights() -> None:
    env = _outer(action_mode="absolute")
    venv = OuterVecEnv.copies(env, 2)
    first, second = (e.children[0] for e in venv.envs)
    assert venv.envs[0] is env and first.subset is second.subset
    before = second.weights.copy()
    venv.reset()
    venv.step(
        np.stack([np.ones(env.action_space.shape, np.float32), -np.ones(env.action_space.shape, np.float32)])
    )
    np.testing.assert_array_equal(first.current(), 1.0)
    np.testing.assert_array_equal(second.current(), -1.0)
    rest = np.setdiff1d(np.arange(before.size), second.subset.indices)
    np.testing.assert_array_equal(second.weights[rest], before[rest])


class TargetBackend:
    """A tiny task: a generated agent scores minus the L1 distance of its weights to ``target``."""

    def __init__(self) -> None:
        self.target = np.zeros(0, np.float32)

    def evaluate(self, jobs: Sequence[EvalJob]) -> list[EvalResult]:
        return [
            EvalResult(
                np.full(len(job.seeds), -float(np.abs(job.weights - self.target).sum())), len(job.seeds)
            )
            for job in jobs
        ]

    def close(self) -> None:
        pass


def test_ppo_learns_on_it() -> None:
    """PPO on the copies moves its generated weights towards the target: the reward must rise."""
    backend = TargetBackend()
    env = _outer(backend)
    child = env.children[0]
    backend.target = child.weights.copy()
    backend.target[child.subset.indices] += 0.5  # reachable: offset mode, action 0.5
    model = PPO(
        "MlpPolicy",
        OuterVecEnv.copies(env, 2),
        n_steps=8,
        batch_size=16,
        learning_rate=1e-2,
        gamma=0.0,
        policy_kwargs={"net_arch": [16], "log_std_init": -1.0},
        seed=0,
        device="cpu",
    )
    rewards: list[float] = []

    class Rewards(BaseCallback):
        def _on_step(self) -> bool:
            rewards.extend(self.locals["rewards"].tolist())
            return True

    model.learn(256, callback=Rewards())
    first, last = np.mean(rewards[:32]), np.mean(rewards[-32:])
    assert len(rewards) == 256 and last > 0.6 * first, f"no learning: {first:.2f} -> {last:.2f}"


def test_trainer_uses_it_for_n_envs(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    data = tiny_dict()
    data["train"]["n_envs"] = 2
    data["hierarchy"]["nodes"][0]["learner"]["kwargs"]["n_steps"] = 4  # 2 copies x 4 = one rollout of 8
    offered: list[float] = []
    offer = BestTracker.offer
    monkeypatch.setattr(
        BestTracker, "offer", lambda self, b, w, screen: offered.append(screen) or offer(self, b, w, screen)
    )
    result = train(parse_config(data), out_dir=tmp_path)
    assert len(offered) == 16  # every copy's generated agent, every step
    with open(result.run_dir / "meta_steps" / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["meta_step"]) for r in rows] == list(range(2, 17, 2))  # each SB3 step: 2 meta-steps
    inner = [int(r["inner_steps"]) for r in rows]
    assert all(b > a for a, b in itertools.pairwise(inner)) and result.inner_steps == inner[-1]
    assert result.meta_steps == 16
    assert result.leaves["inner"].mean == pytest.approx(replayed_mean(result.leaves["inner"]))


def test_n_envs_needs_a_two_tier_hierarchy(tmp_path) -> None:  # type: ignore[no-untyped-def]
    data = tiny_dict()
    data["train"]["n_envs"] = 2
    data["hierarchy"]["nodes"].append(
        {
            "id": "top",
            "learner": {"algo": "ppo", "net_arch": [16], "kwargs": {"n_steps": 8, "batch_size": 8}},
            "outer": {"horizon": 2},
        }
    )
    data["hierarchy"]["nodes"][0]["trainable"] = False
    data["hierarchy"]["edges"].append({"parent": "top", "child": "meta", "strategy": {"size": 4}})
    with pytest.raises(ConfigError, match="n_envs"):
        train(parse_config(data), out_dir=tmp_path)


@pytest.mark.parametrize("recheck", [0, 2])
def test_best_tracker_rechecks_a_new_best_unless_told_not_to(recheck: int) -> None:
    """``recheck_episodes: 0`` keeps the best screened agent as it is, and plays no episode for it."""
    backend = CountingBackend()
    spec = MLPSpec(layers=((4, 2),), activation="identity", head="argmax")
    env = EnvConfig(id="CartPole-v1")
    tracker = BestTracker("inner", env, spec, recheck, np.random.default_rng(0))
    weights = np.zeros(sum(spec.tensor_sizes), dtype=np.float32)
    assert tracker.offer(backend, weights, screen=42.0)
    assert tracker.rechecks == (1 if recheck else 0) and len(backend.calls) == tracker.rechecks
    assert (tracker.best_score == 42.0) == (recheck == 0)
    assert not tracker.offer(backend, weights, screen=41.0)  # below the best screen: never re-checked
