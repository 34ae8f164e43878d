"""Two-tier REIN-2 in about ten lines: PPO writes 1 % of a DQN's weights on CartPole-v1.

Run: python examples/two_tier_cartpole.py [--meta-steps 300] [--from-yaml]
"""

from __future__ import annotations

import argparse

from rein2_tiers import train
from rein2_tiers.config import (
    EdgeConfig,
    EvaluationConfig,
    HierarchyConfig,
    LearnerConfig,
    NodeConfig,
    RunConfig,
    StrategyConfig,
    TrainConfig,
    load_config,
)


def config_in_python(meta_steps: int) -> RunConfig:
    ppo = LearnerConfig(
        algo="ppo",
        kwargs={
            "n_steps": 16,
            "batch_size": 16,
            "learning_rate": 3e-3,
            "gamma": 0.0,
            "policy_kwargs": {"log_std_init": -0.5},
        },
    )
    return RunConfig(
        name="two_tier_cartpole",
        hierarchy=HierarchyConfig(
            nodes=[
                NodeConfig(id="meta", learner=ppo),
                NodeConfig(id="inner", learner=LearnerConfig(algo="dqn"), env="CartPole-v1"),
            ],
            edges=[
                EdgeConfig(
                    parent="meta", child="inner", strategy=StrategyConfig(name="random", fraction=0.01)
                )
            ],
        ),
        evaluation=EvaluationConfig(episodes=10),
        train=TrainConfig(meta_steps=meta_steps),
    )


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--meta-steps", type=int, default=300)
    parser.add_argument("--from-yaml", action="store_true", help="use configs/cartpole_ppo_dqn.yaml instead")
    args = parser.parse_args()
    cfg = (
        load_config("configs/cartpole_ppo_dqn.yaml") if args.from_yaml else config_in_python(args.meta_steps)
    )
    cfg = cfg.model_copy(update={"train": cfg.train.model_copy(update={"meta_steps": args.meta_steps})})
    result = train(cfg, out_dir="runs")
    print(result.summary())
