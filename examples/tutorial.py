"""Tutorial: from a YAML config to a prepared agent that plain SB3 loads and scores; then one for a new task.

Run it from the repository's root (it reads ``configs/tiny_two_tier.yaml``) or give the config's
path; it writes into the folder it is run from (``--out``, default ``tutorial_runs``):

    python examples/tutorial.py
    python examples/tutorial.py --config configs/tiny_two_tier.yaml --out tutorial_runs

Each step below is one thing a user does with rein2_tiers, with the reason in its comments. The
tiny config trains in seconds: a PPO meta-learner writes 5 % of a small DQN's weights on
CartPole-v1. Swap in ``configs/cartpole_ppo_dqn.yaml`` (the paper's setting) for a real run. The
last step asks a bundled conditioned top for an agent for a CartPole variant it never saw.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym

# Step 1. A run is one YAML file, validated into typed objects before anything is built. The same
# objects are the Python API: ``cfg.model_copy(update=...)`` changes a setting without editing the file.
from rein2_tiers import generate, load_config, train
from rein2_tiers.plot import plot

HERE = Path(__file__).resolve().parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    default = HERE.parent / "configs" / "tiny_two_tier.yaml"
    parser.add_argument("--config", type=Path, default=default, help="a two-tier YAML config")
    parser.add_argument("--out", type=Path, default=Path("tutorial_runs"), help="parent of the run directory")
    parser.add_argument("--meta-steps", type=int, default=16, help="meta-steps to train")
    args = parser.parse_args()

    cfg = load_config(args.config)
    cfg = cfg.model_copy(
        update={"seed": 0, "train": cfg.train.model_copy(update={"meta_steps": args.meta_steps})}
    )
    print(f"config {args.config.name}: nodes {[n.id for n in cfg.hierarchy.nodes]}")

    # Step 2. Train. Each meta-step the meta-learner's action is written into the inner DQN's
    # weights, the DQN plays N greedy episodes, and their mean return is the meta-learner's reward.
    # ``train`` makes a new run directory (never overwriting an old one) and returns the run's figures.
    result = train(cfg, out_dir=args.out)
    print(f"trained {result.meta_steps} meta-steps, {result.inner_steps} inner-environment steps")
    print(f"run directory: {result.run_dir}")

    # Step 3. Plot. Every run logs each meta-step with the inner-environment steps it consumed, so
    # the curve is drawn against both axes: meta-steps, and the fair one against plain SB3 agents.
    png = plot([result.run_dir], args.out / "curves.png", title="tutorial: tiny two-tier run")
    print(f"learning curves: {png}")

    # Step 4. The prepared agent: the best generated DQN, exported as a plain SB3 zip. Nothing from
    # rein2_tiers is needed to use it; SB3 loads it and scores it with its own evaluate_policy.
    leaf = result.leaves["inner"]
    from stable_baselines3 import DQN
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor

    env = Monitor(gym.make(leaf.env_id))
    agent = DQN.load(leaf.path, env=env)
    mean, std = evaluate_policy(agent, env, n_eval_episodes=5, deterministic=True)
    print(f"prepared agent {leaf.path}: {mean:.1f} +/- {std:.1f} over 5 episodes (SB3's evaluate_policy)")
    env.close()

    # Step 5. An agent for a task no run trained on. A two-tier run prepares one agent for one task; a
    # conditioned top, trained over a family of tasks, reads a new member through a 10-step probe
    # episode and its action is an agent for it, confirmed on 100 fresh episodes (if it fails, it
    # adapts within ``budget`` inner steps). The bundled top ``cartpole-family`` has never seen a
    # CartPole whose push is reversed and whose pole is 0.9 long (docs/guide/generate.md).
    member = {"force_sign": -1, "length": 0.9}
    made = generate("cartpole-family", member, out=args.out / "new_task_agent.zip", seed=0)
    print(f"generated {made.path}: {made.how}, {made.inner_steps} inner steps, solver: {made.solved}")

    # The zip is a plain SB3 DQN again. Score it on the member itself: gym.make with the member's
    # kwargs (``rein2_tiers`` registers CartPoleFamily-v0 on import).
    env = Monitor(gym.make("CartPoleFamily-v0", **member))
    mean, std = evaluate_policy(DQN.load(made.path, env=env), env, n_eval_episodes=5, deterministic=True)
    print(f"new-task agent {made.path}: {mean:.1f} +/- {std:.1f} over 5 episodes (SB3's evaluate_policy)")
    env.close()


if __name__ == "__main__":
    main()
