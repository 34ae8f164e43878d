# The linear PPO config (Optuna trial 34) at the paper's full CartPole budget, on the tuning seeds:
# on held-out seed 11 it collapsed from 500 to ~9 at meta-step ~2 300 (one failing sample among
# solvers -> a huge update, approx_kl in the thousands -> every later agent fails, every reward equal,
# no gradient ever again). Variants that bound PPO's step.
#   python benchmarks/study.py benchmarks/studies/linear_explore_stability.yaml --workers 2
name: linear_explore_stability
description: CartPole linear PPO at 2 500 meta-steps on seeds 0-2; bounding the update after convergence.
trials:
  - config: configs/cartpole_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      t34: {}
      target_kl_005: {nodes.meta.learner.kwargs.target_kl: 0.05}
      epochs5: {nodes.meta.learner.kwargs.n_epochs: 5}
