# Table 1, Acrobot-v1, meta-steps 700 (all), 3 500 (PPO rows) and 10 000 (best PPO) on seeds never used for tuning;
# paper-faithful vs best.
# Raise meta_steps/snapshots to the paper's later snapshots to continue the finished runs from their checkpoints.
#   rein2 study run benchmarks/studies/table1_acrobot.yaml --workers 2
name: table1_acrobot
record: ../results/table1_acrobot   # the committed trials.csv and report.md (docs/guide/studies.md)
description: Acrobot-v1 REIN-2, paper-faithful vs best, held-out seeds 10, 11, 12.
trials:
  - config: configs/acrobot_ppo_dqn.yaml
    seeds: [10, 11, 12]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
  - config: configs/acrobot_ppo_dqn_best.yaml
    seeds: [10, 11, 12]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
  - config: configs/acrobot_ppo_dqn_best.yaml
    seeds: [10, 11, 12]
    meta_steps: 700
    snapshots: [700]
    window: 50
    variants:
      unnormalized: {nodes.meta.outer.normalize: false}   # our first best (before reward normalisation)
  - config: configs/acrobot_a2c_dqn.yaml
    seeds: [10, 11, 12]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
  - config: configs/acrobot_a2c_dqn_best.yaml
    seeds: [10, 11, 12]
    meta_steps: 700
    snapshots: [700]
    window: 50
    variants:
      base: {}
      unnormalized: {nodes.meta.outer.normalize: false}   # our first best (before reward normalisation)
  - config: configs/acrobot_ppo_dqn_linear_best.yaml   # the linear formulation (docs/record/table1.md)
    seeds: [10, 11, 12]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
    variants:
      base: {}
      # the first linear config, before target_kl (it collapsed after converging on one seed):
      no_target_kl: {nodes.meta.learner.kwargs: {n_steps: 4, batch_size: 4, n_epochs: 20, clip_range: 0.3,
                                                 gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253}}}
      # the wide action Box (acrobot_bound_explore.yaml: better at 700 on the tuning seeds, stable to 10 000)
      bound100_recheck100: {nodes.meta.outer.action_bound: 100.0, evaluation.recheck_episodes: 100}
      # AMSGrad: no large first step after a silence (cp_adam_silence.yaml, acrobot_adam_silence.yaml)
      amsgrad: {nodes.meta.learner.kwargs.policy_kwargs.optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}}
  - config: configs/acrobot_a2c_dqn_linear_best.yaml   # the linear formulation (docs/record/table1.md)
    seeds: [10, 11, 12]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
