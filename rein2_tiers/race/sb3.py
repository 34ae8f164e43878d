"""The SB3 contestants: PPO, A2C, DQN and sb3-contrib ARS with their RL Zoo settings, and DR-PPO.

Each trains on the task's own env (``make_vec_env`` seeded with the run seed); where the zoo
normalises, behind a ``VecNormalize`` whose observation statistics the greedy policy reads. A
domain-randomised PPO (``rein2_tiers.race.dr``) races as ``drppo_zero`` (its saved policy, not
trained further: 100 episodes, a solver at 0 steps if they pass) and ``drppo_ft`` (fine-tuned on
the task with the same zoo settings, refereed from step 0, its saved statistics updating on).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, cast

import numpy as np
from stable_baselines3 import A2C, DQN, PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from rein2_tiers.errors import Rein2Error
from rein2_tiers.evaluation.greedy import Policy
from rein2_tiers.race.referee import Referee, RefereeCallback, Solved
from rein2_tiers.race.task import Task
from rein2_tiers.race.zoo import ZOO

SB3_ALGOS = ("ppo", "a2c", "dqn", "ars")


def greedy(model: Any, normalizer: VecNormalize | None = None) -> Policy:
    """The deterministic policy of an SB3 model, through ``normalizer``'s observation statistics."""
    if normalizer is None:
        return lambda obs: model.predict(obs, deterministic=True)[0]
    return lambda obs: model.predict(cast(np.ndarray, normalizer.normalize_obs(obs)), deterministic=True)[0]


def stats_path(model: Path) -> Path:
    """The ``VecNormalize`` statistics saved beside a DR-PPO zip (where the zoo normalises)."""
    return model.with_suffix(".vecnormalize.pkl")


def _normalized(venv: VecEnv, hp: dict[str, Any], init: Path | None) -> VecEnv:
    norm = hp.get("normalize")
    if not norm:
        return venv
    if init is None:
        return VecNormalize(venv, gamma=hp["kwargs"].get("gamma", 0.99), **norm)
    if not stats_path(init).is_file():
        raise Rein2Error(f"no VecNormalize statistics at {stats_path(init)} beside {init}")
    stats = VecNormalize.load(str(stats_path(init)), venv)
    stats.training = True  # fine-tuning goes on updating them, as the DR training did
    return stats


def _model(algo: str, hp: dict[str, Any], venv: VecEnv, seed: int) -> Any:
    if algo == "ars":
        from sb3_contrib import ARS

        cls: Any = ARS
    else:
        cls = {"ppo": PPO, "a2c": A2C, "dqn": DQN}[algo]
    return cls(hp.get("policy", "MlpPolicy"), venv, seed=seed, device="cpu", **hp["kwargs"])


def sb3_run(
    algo: str, task: Task, seed: int, budget: int, referee: Referee, init: Path | None = None
) -> tuple[int, dict[str, Any]]:
    """``algo`` (or, with ``init``, a saved PPO fine-tuned) on the task until solved or ``budget``."""
    hp = ZOO[algo][task.zoo_env]
    venv = make_vec_env(task.env_id, n_envs=hp.get("n_envs", 1), seed=seed, env_kwargs=dict(task.kwargs))
    venv = _normalized(venv, hp, init)
    if init is not None:
        model: Any = PPO.load(init, env=venv, device="cpu")  # saved with these same zoo settings
        model.set_random_seed(seed)
    else:
        model = _model(algo, hp, venv, seed)
    act = greedy(model, venv if isinstance(venv, VecNormalize) else None)
    try:
        if init is not None:
            referee.check(0, act)  # the zero-shot policy first
        model.learn(budget, callback=RefereeCallback(referee, act))
    except Solved:
        pass
    return int(model.num_timesteps), hp


def drppo_zero_run(path: Path, task: Task, referee: Referee) -> tuple[int, dict[str, Any]]:
    """The saved DR-PPO's greedy policy on 100 confirmation episodes; a solver at 0 steps if they pass."""
    model = PPO.load(path, device="cpu")
    stats = None
    if ZOO["ppo"][task.zoo_env].get("normalize"):
        if not stats_path(path).is_file():
            raise Rein2Error(f"no VecNormalize statistics at {stats_path(path)} beside {path}")
        stats = VecNormalize.load(
            str(stats_path(path)), make_vec_env(task.env_id, env_kwargs=dict(task.kwargs))
        )
        stats.training = False
    score = referee.confirm_score(greedy(model, stats))
    referee.confirmations.append({"env_steps": 0, "score_100": score})
    if score >= referee.threshold:
        referee.confirmed = 0
    return 0, {}
