# MountainCar linear PPO/A2C over 5 000 meta-steps on the tuning seeds: on held-out seed 10 the first
# MountainCar PPO config (trial 5: one epoch, lr 2.9e-2) fell from ~-130 to -200 at ~6 000 meta-steps and
# stayed there (every reward equal: no gradient). Candidates with bounded updates.
#   rein2 study run benchmarks/studies/linear_explore_mc_stability.yaml --workers 2
name: linear_explore_mc_stability
record: ../results/linear_explore_mc_stability   # the committed trials.csv and report.md (docs/guide/studies.md)
description: MountainCar linear meta-learners at 5 000 meta-steps on seeds 0-2; which ones stay off the -200 floor.
trials:
  - config: configs/mountaincar_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 5000
    snapshots: [250, 1000, 5000]
    window: 50
    variants:
      # (the config now carries trial 23 + target_kl, this study's outcome; trial 5 spelled out)
      t5: {nodes.meta.learner.learning_rate_times_k: 0.263, nodes.meta.learner.kwargs: {n_steps: 16, batch_size: 16, n_epochs: 1, clip_range: 0.3, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.488}}}
      t34_target_kl: {nodes.meta.learner.learning_rate_times_k: 0.134, nodes.meta.learner.kwargs: {n_steps: 4, batch_size: 4, n_epochs: 20, clip_range: 0.3, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253}, target_kl: 0.05}}
      t23_target_kl: {nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 8, batch_size: 8, n_epochs: 10, clip_range: 0.3, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.186}, target_kl: 0.05}}
  - config: configs/mountaincar_a2c_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 5000
    snapshots: [250, 1000, 5000]
    window: 50
