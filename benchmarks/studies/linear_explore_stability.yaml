# The linear PPO config (Optuna trial 34) at the paper's full CartPole budget, on the tuning seeds:
# on held-out seed 11 it collapsed from 500 to ~9 at meta-step ~2 300 (one failing sample among
# solvers -> a huge update, approx_kl in the thousands -> every later agent fails, every reward equal,
# no gradient ever again). Variants that bound PPO's step.
#   rein2 study run benchmarks/studies/linear_explore_stability.yaml --workers 2
name: linear_explore_stability
record: ../results/linear_explore_stability   # the committed trials.csv and report.md (docs/guide/studies.md)
description: CartPole linear PPO at 2 500 meta-steps on seeds 0-2; bounding the update after convergence.
trials:
  - config: configs/cartpole_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    # (the config now carries target_kl 0.05, this study's outcome; the variants spell out their kwargs)
    variants:
      t34: {nodes.meta.learner.kwargs: {n_steps: 4, batch_size: 4, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                                        ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253}}}
      target_kl_005: {nodes.meta.learner.kwargs.target_kl: 0.05}
      epochs5: {nodes.meta.learner.kwargs: {n_steps: 4, batch_size: 4, n_epochs: 5, clip_range: 0.3, gamma: 0.0,
                                            ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253}}}
