# The wide action Box (mc_bound_explore.yaml) lifts MountainCar's plateau but learns more slowly at first:
# -167.5 +- 21.6 @ 250 on seeds 0-2 and about -197 on held-out seeds 10 and 11, against -131 for the clipped
# Box. Which Box width, or which starting exploration, keeps the early speed? Tuning seeds 0-2, 1 000 meta-steps.
#   rein2 study run benchmarks/studies/mc_bound_early.yaml --workers 2
name: mc_bound_early
record: ../results/mc_bound_early   # the committed trials.csv and report.md (docs/guide/studies.md)
description: MountainCar PPO linear, the first 1 000 meta-steps, action Box widths and starting log_std; seeds 0-2.
trials:
  - config: configs/mountaincar_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 50
    variants:
      bound1: {}
      bound2: {nodes.meta.outer.action_bound: 2.0}
      bound5: {nodes.meta.outer.action_bound: 5.0}
      bound20: {nodes.meta.outer.action_bound: 20.0}
      bound100: {nodes.meta.outer.action_bound: 100.0}
      bound100_std07: {nodes.meta.outer.action_bound: 100.0, nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 0.7}
      bound100_std12: {nodes.meta.outer.action_bound: 100.0, nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 1.2}
