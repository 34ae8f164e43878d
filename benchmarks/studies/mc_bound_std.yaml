# The wide action Box with a wider starting exploration: mc_bound_early.yaml found log_std_init 1.2 keeps the
# clipped Box's early speed (-149.7 @ 250 vs -148.4) with the wide Box's later gain. Does it hold to 20 000
# meta-steps? Tuning seeds 0-2; 100-episode re-checks (selection only) since the held-out bound100 run on
# seed 11 prepared a lucky agent (-112.4) with 20.
#   rein2 study run benchmarks/studies/mc_bound_std.yaml --workers 2
name: mc_bound_std
record: ../results/mc_bound_std   # the committed trials.csv and report.md (docs/guide/studies.md)
description: MountainCar PPO linear, action_bound 100, log_std_init 1.2, 20 000 meta-steps; seeds 0-2.
trials:
  - config: configs/mountaincar_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 20000
    snapshots: [250, 5000, 20000]
    window: 50
    variants:
      bound100_std12_recheck100: {nodes.meta.outer.action_bound: 100.0, evaluation.recheck_episodes: 100,
                                  nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 1.2}
