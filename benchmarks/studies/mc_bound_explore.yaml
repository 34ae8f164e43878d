# MountainCar's -130 plateau is a clip corner: SB3 clips each sample to the action Box, the PPO meta-policy's
# means drift past +-1 (8 of 9 by >= 7.7 sigma at 150 000 meta-steps), every sample becomes the same agent
# ("push with the velocity", -129.9) and the gradient is zero (docs/record/table1.md). A linear argmax
# Q-network only cares about the direction of its weight vector, so a wide Box (outer.action_bound 100)
# removes the corners without changing which agents can be generated. Tuning seeds 0-2, 20 000 meta-steps.
#   rein2 study run benchmarks/studies/mc_bound_explore.yaml --workers 2
name: mc_bound_explore
record: ../results/mc_bound_explore   # the committed trials.csv and report.md (docs/guide/studies.md)
description: MountainCar linear agents with a wide action Box (no clip corners); tuning seeds 0-2.
trials:
  - config: configs/mountaincar_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 20000
    snapshots: [250, 5000, 20000]
    window: 50
    variants:
      bound100: {nodes.meta.outer.action_bound: 100.0}
      bound100_recheck100: {nodes.meta.outer.action_bound: 100.0, evaluation.recheck_episodes: 100}
  - config: configs/mountaincar_a2c_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 20000
    snapshots: [250, 5000, 20000]
    window: 50
    variants:
      bound100_recheck100: {nodes.meta.outer.action_bound: 100.0, evaluation.recheck_episodes: 100}
      bound100: {nodes.meta.outer.action_bound: 100.0}
