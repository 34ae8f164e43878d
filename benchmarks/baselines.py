"""The fair comparison: plain SB3 agents trained on the inner env, scored against env steps.

REIN-2's cost is inner-environment steps (every meta-step is N whole episodes), so the baseline
axis is env steps, not updates. Prints the greedy 10-episode score of PPO and DQN (RL Zoo
hyperparameters for CartPole-v1) every ``--every`` env steps.

    python benchmarks/baselines.py --env CartPole-v1 --steps 100000 --every 10000
"""

from __future__ import annotations

import argparse

import numpy as np
from stable_baselines3 import DQN, PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

ZOO = {  # rl-baselines3-zoo hyperparams/{ppo,dqn}.yml, CartPole-v1 (constant learning rates)
    "ppo": (
        PPO,
        8,
        {
            "n_steps": 32,
            "batch_size": 256,
            "gae_lambda": 0.8,
            "gamma": 0.98,
            "n_epochs": 20,
            "ent_coef": 0.0,
            "learning_rate": 1e-3,
            "clip_range": 0.2,
        },
    ),
    "dqn": (
        DQN,
        1,
        {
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
    ),
}


class ScoreEvery(BaseCallback):
    def __init__(self, env_id: str, every: int, seed: int) -> None:
        super().__init__()
        self.env_id, self.every, self.seed, self.next = env_id, every, seed, every
        self.rows: list[tuple[int, float]] = []

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.next:
            self.next += self.every
            env = make_vec_env(self.env_id, n_envs=1, seed=self.seed + 1000)
            mean, _ = evaluate_policy(self.model, env, n_eval_episodes=10, deterministic=True)
            self.rows.append((self.num_timesteps, float(mean)))
        return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="CartPole-v1")
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--every", type=int, default=10_000)
    parser.add_argument("--algos", nargs="+", default=["ppo", "dqn"], choices=sorted(ZOO))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    for name in args.algos:
        cls, n_envs, kwargs = ZOO[name]
        model = cls(
            "MlpPolicy", make_vec_env(args.env, n_envs=n_envs, seed=args.seed), seed=args.seed, **kwargs
        )
        callback = ScoreEvery(args.env, args.every, args.seed)
        model.learn(args.steps, callback=callback)
        print(f"| {name} | " + " | ".join(f"{s:,}: {m:.1f}" for s, m in callback.rows) + " |", flush=True)
        first = next((s for s, m in callback.rows if m >= 475), None)
        print(
            f"  {name}: first 10-episode score >= 475 at {first if first else 'never'} env steps"
            f" (final {np.round(callback.rows[-1][1], 1)})"
        )


if __name__ == "__main__":
    main()
