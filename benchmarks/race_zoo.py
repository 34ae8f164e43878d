"""The race's baselines: SB3 PPO / A2C / DQN and sb3-contrib ARS with RL Zoo settings, and CMA-ES.

CMA-ES searches the very Q-net REIN-2 writes (``cmaes``: SB3's DQN ``MlpPolicy`` [64, 64];
``cmaes_linear``: the linear one), every candidate episode counted as cost. Imported through
``benchmarks/race.py``.
"""

from __future__ import annotations

from typing import Any, cast

import gymnasium as gym
import numpy as np
from race_referee import FITNESS_SEEDS, Episodes, NumpyQNet, Referee, RefereeCallback, Solved
from stable_baselines3 import A2C, DQN, PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

# RL Zoo hyperparameters, copied from rl-baselines3-zoo hyperparams/{ppo,a2c,dqn,ars}.yml (master).
# Where the zoo uses a linear schedule (PPO CartPole-v1: learning_rate lin_0.001, clip_range lin_0.2)
# the race uses the constant start value: a schedule needs the run length, and a race that stops at
# its first solver has none. ``normalize`` is the zoo's VecNormalize (obs and reward unless stated);
# the greedy evaluations read observations through the training run's frozen obs statistics.
NORM = {"norm_obs": True, "norm_reward": True}
# ars.yml "pendulum-params", reused by the zoo for Acrobot-v1 and MountainCar-v0
ARS_TUNED: dict[str, Any] = {
    "policy": "MlpPolicy",
    "n_envs": 1,
    "normalize": {"norm_obs": True, "norm_reward": False},
    "kwargs": {
        "learning_rate": 0.018,
        "n_delta": 4,
        "n_top": 1,
        "delta_std": 0.1,
        "policy_kwargs": {"net_arch": [16]},
        "zero_policy": False,
    },
}
ZOO: dict[str, dict[str, dict[str, Any]]] = {
    "ppo": {  # hyperparams/ppo.yml
        "CartPole-v1": {
            "n_envs": 8,
            "kwargs": {
                "n_steps": 32,
                "batch_size": 256,
                "gae_lambda": 0.8,
                "gamma": 0.98,
                "n_epochs": 20,
                "ent_coef": 0.0,
                "learning_rate": 1e-3,  # zoo: lin_0.001
                "clip_range": 0.2,  # zoo: lin_0.2
            },
        },
        "Acrobot-v1": {
            "n_envs": 16,
            "normalize": NORM,
            "kwargs": {"n_steps": 256, "gae_lambda": 0.94, "gamma": 0.99, "n_epochs": 4, "ent_coef": 0.0},
        },
        "MountainCar-v0": {
            "n_envs": 16,
            "normalize": NORM,
            "kwargs": {"n_steps": 16, "gae_lambda": 0.98, "gamma": 0.99, "n_epochs": 4, "ent_coef": 0.0},
        },
    },
    "a2c": {  # hyperparams/a2c.yml
        "CartPole-v1": {"n_envs": 8, "kwargs": {"ent_coef": 0.0}},
        "Acrobot-v1": {"n_envs": 16, "normalize": NORM, "kwargs": {"ent_coef": 0.0}},
        "MountainCar-v0": {"n_envs": 16, "normalize": NORM, "kwargs": {"ent_coef": 0.0}},
    },
    "dqn": {  # hyperparams/dqn.yml
        "CartPole-v1": {
            "kwargs": {
                "learning_rate": 2.3e-3,
                "batch_size": 64,
                "buffer_size": 100_000,
                "learning_starts": 1000,
                "gamma": 0.99,
                "target_update_interval": 10,
                "train_freq": 256,
                "gradient_steps": 128,
                "exploration_fraction": 0.16,
                "exploration_final_eps": 0.04,
                "policy_kwargs": {"net_arch": [256, 256]},
            },
        },
        "Acrobot-v1": {
            "kwargs": {
                "learning_rate": 6.3e-4,
                "batch_size": 128,
                "buffer_size": 50_000,
                "learning_starts": 0,
                "gamma": 0.99,
                "target_update_interval": 250,
                "train_freq": 4,
                "gradient_steps": -1,
                "exploration_fraction": 0.12,
                "exploration_final_eps": 0.1,
                "policy_kwargs": {"net_arch": [256, 256]},
            },
        },
        "MountainCar-v0": {
            "kwargs": {
                "learning_rate": 4e-3,
                "batch_size": 128,
                "buffer_size": 10_000,
                "learning_starts": 1000,
                "gamma": 0.98,
                "target_update_interval": 600,
                "train_freq": 16,
                "gradient_steps": 8,
                "exploration_fraction": 0.2,
                "exploration_final_eps": 0.07,
                "policy_kwargs": {"net_arch": [256, 256]},
            },
        },
    },
    "ars": {  # hyperparams/ars.yml (sb3-contrib ARS)
        "CartPole-v1": {"policy": "LinearPolicy", "n_envs": 1, "kwargs": {"n_delta": 2}},
        "Acrobot-v1": ARS_TUNED,
        "MountainCar-v0": {**ARS_TUNED, "kwargs": {**ARS_TUNED["kwargs"], "n_delta": 8}},
    },
}
# CMA-ES over the inner network REIN-2 writes (SB3 DQN MlpPolicy q_net, default net_arch [64, 64]).
# sigma0 0.1 around SB3's initialisation; separable CMA-ES (diagonal covariance, the ``cma`` option
# CMA_diagonal): full covariance on 4 610+ dimensions costs O(n^2) per sample and O(n^3) per
# eigendecomposition, far more wall time than the episodes themselves. Population: cma's default
# 4 + 3 ln(n) (29 on CartPole).
CMAES: dict[str, Any] = {
    "sigma0": 0.1,
    "episodes": 10,
    "options": {"CMA_diagonal": True},
    "net_arch": [64, 64],
}
# The same CMA-ES over the linear Q-net (net_arch []) the linear REIN-2 configs write: 9-21 weights, so
# full covariance; sigma0 0.5 (SB3's initialisation of such a layer is ~U(-0.5, 0.5)).
CMAES_LINEAR: dict[str, Any] = {"sigma0": 0.5, "episodes": 10, "options": {}, "net_arch": []}
# The baselines by ``--algos`` name (REIN-2's are ``race_rein2.REIN2``).
BASELINES = ["ppo", "a2c", "dqn", "ars", "cmaes", "cmaes_linear"]


def sb3_run(algo: str, env_id: str, seed: int, budget: int, referee: Referee) -> tuple[int, dict[str, Any]]:
    hp = ZOO[algo][env_id]
    venv = make_vec_env(env_id, n_envs=hp.get("n_envs", 1), seed=seed)
    norm = hp.get("normalize")
    if norm:
        venv = VecNormalize(venv, gamma=hp["kwargs"].get("gamma", 0.99), **norm)
    if algo == "ars":
        from sb3_contrib import ARS

        cls: Any = ARS
    else:
        cls = {"ppo": PPO, "a2c": A2C, "dqn": DQN}[algo]
    model = cls(hp.get("policy", "MlpPolicy"), venv, seed=seed, device="cpu", **hp["kwargs"])

    def act(obs: np.ndarray) -> np.ndarray:
        if isinstance(venv, VecNormalize):
            obs = cast(np.ndarray, venv.normalize_obs(obs))  # a Box env: never the dict form
        return model.predict(obs, deterministic=True)[0]

    try:
        model.learn(budget, callback=RefereeCallback(referee, act))
    except Solved:
        pass
    return int(model.num_timesteps), hp


def cmaes_run(
    env_id: str, seed: int, budget: int, referee: Referee, settings: dict[str, Any] = CMAES
) -> tuple[int, dict[str, Any]]:
    import cma

    kwargs = {"net_arch": settings["net_arch"]}
    model = DQN("MlpPolicy", gym.make(env_id), seed=seed, device="cpu", policy_kwargs=kwargs)  # SB3's init
    params = [p.detach().cpu().numpy().astype(np.float64) for p in model.q_net.parameters()]
    net = NumpyQNet([p.shape for p in params])
    x0 = np.concatenate([p.ravel() for p in params])
    options = {**settings["options"], "seed": 1000 + seed, "verbose": -9}
    es = cma.CMAEvolutionStrategy(x0, settings["sigma0"], options)
    fitness_rng = np.random.default_rng([seed, 0])
    episodes = Episodes(env_id)
    steps, generation = 0, 0
    referee.extra = {"n_weights": int(x0.size), "popsize": int(es.popsize), "first_candidate_hit": None}
    try:
        while steps < budget:
            candidates = es.ask()
            fits: list[float] = []
            for x in candidates:
                seeds = fitness_rng.integers(*FITNESS_SEEDS, size=settings["episodes"])
                returns, n = episodes.run(net.policy(x), seeds)
                steps += n
                fits.append(float(returns.mean()))
                if fits[-1] >= referee.threshold and referee.extra["first_candidate_hit"] is None:
                    referee.extra["first_candidate_hit"] = steps
                if referee.due(steps):
                    referee.check(steps, net.policy(es.mean))
                if steps >= budget:
                    break
            if len(fits) < len(candidates):
                break
            es.tell(candidates, [-f for f in fits])
            generation += 1
    except Solved:
        pass
    referee.extra["generations"] = generation
    hp = {k: settings[k] for k in ("sigma0", "episodes", "options", "net_arch")}
    return steps, {**hp, "popsize": int(es.popsize)}
