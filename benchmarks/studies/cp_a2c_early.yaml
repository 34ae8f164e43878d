# The CartPole A2C linear config solves (prepared 500.0, 499.7, 480.8 held-out) but its 75 cell (105.9 held-out,
# 181.2 +- 73.9 on the tuning seeds) is below the paper's PPO row (207.2). Settings not tried before
# (linear_explore_cross tried log_std 0.19, n_steps 16 and lr x3: all slower). Tuning seeds 0-2, 1 000 meta-steps.
#   rein2 study run benchmarks/studies/cp_a2c_early.yaml --workers 2
name: cp_a2c_early
record: ../results/cp_a2c_early   # the committed trials.csv and report.md (docs/guide/studies.md)
description: CartPole A2C linear, the first 1 000 meta-steps; n_steps, log_std and lr; seeds 0-2.
trials:
  - config: configs/cartpole_a2c_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 1000
    snapshots: [75, 1000]
    window: 50
    variants:
      base: {}
      n_steps4: {nodes.meta.learner.kwargs.n_steps: 4}
      std_m1: {nodes.meta.learner.kwargs.policy_kwargs.log_std_init: -1.0}
      lr15: {nodes.meta.learner.learning_rate_times_k: 0.06}
      lr05: {nodes.meta.learner.learning_rate_times_k: 0.02}
  # the best early one, carried to the full 2 500 meta-steps (does it hold, or collapse?)
  - config: configs/cartpole_a2c_dqn_linear_best.yaml
    label: cartpole_a2c_dqn_linear_best_2500
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      n_steps4: {nodes.meta.learner.kwargs.n_steps: 4}
