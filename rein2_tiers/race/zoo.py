"""The RL Zoo settings of the race's baselines (SB3 PPO, A2C, DQN, sb3-contrib ARS) and CMA-ES's.

Plain data, copied from rl-baselines3-zoo ``hyperparams/{ppo,a2c,dqn,ars}.yml`` (master), keyed by
the env whose settings they are (a family member races with its base env's: ``Task.zoo_env``).
"""

from __future__ import annotations

from typing import Any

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
