"""A three-tier factory built in Python: one PPO writes three meta-learners, each of which writes a DQN.

    top (PPO) -> cartpole_meta (PPO)    -> cartpole    (DQN, CartPole-v1)
              -> acrobot_meta (A2C)     -> acrobot     (DQN, Acrobot-v1)
              -> mountaincar_meta (PPO) -> mountaincar (DQN, MountainCar-v0)

The config objects are the same ones a YAML file is validated into (see
configs/three_tier_factory.yaml for the documented YAML twin). The budget is small so the
example finishes in about a minute; the prepared agents are not expected to be good yet.

    python examples/three_tier_factory.py --meta-steps 32
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from rein2_tiers.config import (
    EdgeConfig,
    EnvConfig,
    EvaluationConfig,
    HierarchyConfig,
    LearnerConfig,
    NodeConfig,
    OuterConfig,
    RunConfig,
    StrategyConfig,
    TrainConfig,
)
from rein2_tiers.run import train

# inner task -> (gymnasium env, algorithm of the meta-learner that generates its DQN)
TASKS = {
    "cartpole": ("CartPole-v1", "ppo"),
    "acrobot": ("Acrobot-v1", "a2c"),
    "mountaincar": ("MountainCar-v0", "ppo"),
}
BLOCK = 8  # meta-steps one agent trains before the next; the on-policy rollouts fit in it


def meta_learner(algo: str) -> LearnerConfig:
    """A small on-policy meta-learner whose rollout is exactly one training block."""
    kwargs: dict[str, object] = {"n_steps": BLOCK, "gamma": 0.9}
    if algo == "ppo":
        kwargs |= {"batch_size": BLOCK, "n_epochs": 4}
    return LearnerConfig(algo=algo, net_arch=[32], kwargs=kwargs)


def edge(parent: str, child: str, strategy: str) -> EdgeConfig:
    """parent writes 1 % of child's acting weights, picked by ``strategy``."""
    return EdgeConfig(parent=parent, child=child, strategy=StrategyConfig(name=strategy, fraction=0.01))


def task_branch(task: str, env_id: str, algo: str) -> tuple[list[NodeConfig], list[EdgeConfig]]:
    """One middle meta-learner and the DQN it generates, hung under the top node.

    normalize: the middle reward is (score - random) / (solved - random), so the top's mean
    over three different tasks compares like with like. The top writes the middle node's
    output layer first (output_first); the middle writes a random 1 % of the Q-net (RBV).
    """
    middle = f"{task}_meta"
    nodes = [
        NodeConfig(id=middle, learner=meta_learner(algo), outer=OuterConfig(horizon=BLOCK, normalize=True)),
        NodeConfig(id=task, learner=LearnerConfig(algo="dqn"), env=EnvConfig(id=env_id)),
    ]
    return nodes, [edge("top", middle, "output_first"), edge(middle, task, "random")]


def build_config(meta_steps: int, backend: str, seed: int, out_dir: str) -> RunConfig:
    """The whole hierarchy as config objects; the top nudges (offset 0.1) rather than replaces weights."""
    nodes = [
        NodeConfig(
            id="top",
            learner=meta_learner("ppo"),
            outer=OuterConfig(horizon=BLOCK, action_mode="offset", action_scale=0.1),
        )
    ]
    edges: list[EdgeConfig] = []
    for task, (env_id, algo) in TASKS.items():
        more_nodes, more_edges = task_branch(task, env_id, algo)
        nodes += more_nodes
        edges += more_edges
    return RunConfig(
        name="three_tier_example",
        seed=seed,
        hierarchy=HierarchyConfig(nodes=nodes, edges=edges),
        evaluation=EvaluationConfig(backend=backend, episodes=5, recheck_episodes=10, final_episodes=20),
        train=TrainConfig(
            meta_steps=meta_steps,
            block_steps=BLOCK,
            checkpoint_every=meta_steps,
            out_dir=out_dir,
            log_formats=["csv"],
            progress_bar=False,
        ),
    )


def reward_trend(progress: Path) -> list[str]:
    """First and last reward of every meta-learner, from the run's meta-step log."""
    with progress.open() as f:
        rows = list(csv.DictReader(f))
    nodes = sorted(k.removesuffix("/reward") for k in rows[0] if k.endswith("/reward"))
    return [
        f"  {n:<18} reward {float(rows[0][f'{n}/reward']):+.3f} -> {float(rows[-1][f'{n}/reward']):+.3f}"
        for n in nodes
    ]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--meta-steps", type=int, default=32, help="factory meta-steps (default 32)")
    parser.add_argument("--backend", default="vector", help="serial, vector (default) or ray")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="runs/examples", help="parent folder of the run directory")
    args = parser.parse_args(argv)
    result = train(build_config(args.meta_steps, args.backend, args.seed, args.out))
    print(result.summary())
    print(f"  {result.inner_steps / result.meta_steps:,.0f} inner-env steps per meta-step")
    print("\n".join(reward_trend(result.run_dir / "meta_steps" / "progress.csv")))


if __name__ == "__main__":
    main()
