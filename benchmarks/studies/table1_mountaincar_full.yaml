# Table 1, MountainCar-v0, the paper's later snapshots (70 000 and 150 000 meta-steps), held-out seeds 10, 11, 12.
# Sized by benchmarks/meta_throughput.py: one trial of
# 70 000 meta-steps takes ~9-15 min of one core, 150 000 ~20-32 min, while every agent still fails (a better
# agent ends its episodes earlier, so a run only gets faster). 18 trials: ~3.2 h of one core at 70 000, ~6.4 h
# at 150 000 (half that with --workers 2 on an idle machine).
#   rein2 study run benchmarks/studies/table1_mountaincar_full.yaml --workers 2
#   rein2 study run benchmarks/studies/table1_mountaincar_full.yaml --only 'mountaincar_ppo_dqn_best-base-s10'
# Now at 70 000; raise meta_steps to 150000 and add 150000 to snapshots to continue every finished run from its
# checkpoint (the study runner resumes them).
name: table1_mountaincar_full
record: ../results/table1_mountaincar_full   # the committed trials.csv and report.md (docs/guide/studies.md)
description: >-
  MountainCar-v0 REIN-2 at the paper's 70 000 / 150 000 meta-steps, paper-faithful vs best, held-out seeds 10, 11, 12.
  Variant population: train.n_envs 8 with n_steps 1 (8 agents scored per SB3 step, in one backend call). With
  observation zeros and gamma 0 the outer MDP is a bandit, so this is the same update (8 samples of one policy,
  the same epochs and minibatch) as n_steps 8 on one env, only with other random draws.
trials:
  - config: configs/mountaincar_ppo_dqn.yaml
    seeds: [10, 11, 12]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
  - config: configs/mountaincar_ppo_dqn_best.yaml
    seeds: [10, 11, 12]
    meta_steps: 70000
    snapshots: [250, 70000]
    window: 50
    variants:
      base: {}
      population: {train.n_envs: 8, nodes.meta.learner.kwargs.n_steps: 1}
  - config: configs/mountaincar_a2c_dqn.yaml
    seeds: [10, 11, 12]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
  - config: configs/mountaincar_a2c_dqn_best.yaml
    seeds: [10, 11, 12]
    meta_steps: 70000
    snapshots: [250, 70000]
    window: 50
    variants:
      base: {}
      population: {train.n_envs: 8, nodes.meta.learner.kwargs.n_steps: 1}
  - config: configs/mountaincar_ppo_dqn_linear_best.yaml   # the linear formulation (docs/record/table1.md)
    seeds: [10, 11, 12]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    variants:
      base: {}
      solve: {evaluation.recheck_episodes: 100, nodes.meta.learner.kwargs.policy_kwargs.log_std_init: -2.0}
      bound100: {nodes.meta.outer.action_bound: 100.0}   # no clip corners (mc_bound_explore.yaml)
      # the same learning, 100-episode re-checks: bound100's tracker kept a lucky agent on seed 11 (-112.4)
      bound100_recheck100: {nodes.meta.outer.action_bound: 100.0, evaluation.recheck_episodes: 100}
      # + a wider starting exploration, which keeps the clipped Box's early speed (mc_bound_early, mc_bound_std)
      bound100_std12_recheck100: {nodes.meta.outer.action_bound: 100.0, evaluation.recheck_episodes: 100,
                                  nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 1.2}
      # the held-out bound100 runs' means grew past 100 by 150 000 meta-steps (seed 12: to 113.5, the corner
      # again, -135.2): a Box the means never reach in a run
      bound1000_std12_recheck100: {nodes.meta.outer.action_bound: 1000.0, evaluation.recheck_episodes: 100,
                                   nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 1.2}
  - config: configs/mountaincar_a2c_dqn_linear_best.yaml   # the linear formulation (docs/record/table1.md)
    seeds: [10, 11, 12]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    variants:
      base: {}
      solve: {evaluation.recheck_episodes: 100}
      bound100: {nodes.meta.outer.action_bound: 100.0}   # no clip corners (mc_bound_explore.yaml)
      # = configs/mountaincar_a2c_dqn_linear_wide_best.yaml: + 100-episode re-checks, as the PPO one (selection only)
      bound100_recheck100: {nodes.meta.outer.action_bound: 100.0, evaluation.recheck_episodes: 100}
