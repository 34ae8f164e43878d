# Table 1, CartPole-v1, at the paper's budget (2 500 meta-steps), on seeds never used for tuning.
# The paper-faithful configs beside our best formulation (docs/record/table1.md).
#   rein2 study run benchmarks/studies/table1_cartpole.yaml --workers 2
name: table1_cartpole
record: ../results/table1_cartpole   # the committed trials.csv and report.md (docs/guide/studies.md)
description: CartPole-v1 REIN-2 at 2 500 meta-steps; paper-faithful vs best; held-out seeds 10, 11, 12.
trials:
  - config: configs/cartpole_ppo_dqn.yaml
    seeds: [10, 11, 12]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
  - config: configs/cartpole_ppo_dqn_best.yaml
    seeds: [10, 11, 12]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      base: {}
      unnormalized: {nodes.meta.outer.normalize: false}   # our first best (before reward normalisation)
  - config: configs/cartpole_a2c_dqn.yaml
    seeds: [10, 11, 12]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
  - config: configs/cartpole_a2c_dqn_best.yaml
    seeds: [10, 11, 12]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      base: {}
      unnormalized: {nodes.meta.outer.normalize: false}   # our first best (before reward normalisation)
  - config: configs/cartpole_ppo_dqn_linear_best.yaml   # the linear formulation (docs/record/table1.md)
    seeds: [10, 11, 12]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      base: {}
      # the first linear config, before target_kl (it collapsed after converging on one seed):
      no_target_kl: {nodes.meta.learner.kwargs: {n_steps: 4, batch_size: 4, n_epochs: 20, clip_range: 0.3,
                                                 gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253}}}
      recheck100: {evaluation.recheck_episodes: 100}   # selection only (linear_bound_explore.yaml)
      # a Box of +-2: as fast at 75 on the tuning seeds, less clipping (cp_robust_explore.yaml)
      bound2_recheck100: {nodes.meta.outer.action_bound: 2.0, evaluation.recheck_episodes: 100}
      # recheck100 with AMSGrad: no large first step after a silence (cp_adam_silence.yaml)
      recheck100_amsgrad: {evaluation.recheck_episodes: 100,
                           nodes.meta.learner.kwargs.policy_kwargs.optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}}
  - config: configs/cartpole_a2c_dqn_linear_best.yaml   # the linear formulation (docs/record/table1.md)
    seeds: [10, 11, 12]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      base: {}
      n_steps4: {nodes.meta.learner.kwargs.n_steps: 4}   # faster at 75 on the tuning seeds (cp_a2c_early.yaml)
