# The wide action Box of the MountainCar wide configs (mc_bound_explore.yaml) on the Acrobot linear configs.
# Tuning seeds 0-2, 700 meta-steps (the paper's first Acrobot snapshot). The bound-1 rows on the same seeds and
# budget are in docs/record/table1.md ("What we tried"; linear_explore_cross / linear_explore_perenv).
#   rein2 study run benchmarks/studies/acrobot_bound_explore.yaml --workers 2
name: acrobot_bound_explore
record: ../results/acrobot_bound_explore   # the committed trials.csv and report.md (docs/guide/studies.md)
description: The Acrobot linear configs with outer.action_bound 100; tuning seeds 0-2, 700 meta-steps.
trials:
  - config: configs/acrobot_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 700
    snapshots: [250, 700]
    window: 50
    variants:
      bound100: {nodes.meta.outer.action_bound: 100.0}
  - config: configs/acrobot_a2c_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 700
    snapshots: [250, 700]
    window: 50
    variants:
      bound100: {nodes.meta.outer.action_bound: 100.0}
  # PPO's bound100 (better at 250 and 700 above), carried to the paper's full 10 000 meta-steps on the
  # same tuning seeds: does it hold, or collapse after converging as the CartPole wide ones did?
  - config: configs/acrobot_ppo_dqn_linear_best.yaml
    label: acrobot_ppo_dqn_linear_best_10000
    seeds: [0, 1, 2]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
    variants:   # with the 100-episode re-checks of the other wide configs (selection only)
      bound100_recheck100: {nodes.meta.outer.action_bound: 100.0, evaluation.recheck_episodes: 100}
