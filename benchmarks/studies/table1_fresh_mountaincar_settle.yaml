# Table 1, MountainCar-v0, the two settle configs on ten FRESH seeds 600-609 (never used before: 0-2 tuned
# them in mc_settle_tune.yaml), paper budget (150 000 meta-steps; snapshots 250 / 70 000 / 150 000). The
# window ends at t: (t - 50, t] (no look-ahead); the report adds the centred figure, a 95 % bootstrap interval
# and a verdict per cell. About 4-5 min of one core a trial (rollouts of 8 agents in one backend call).
#   rein2 study run benchmarks/studies/table1_fresh_mountaincar_settle.yaml --workers 2
#   rein2 study report benchmarks/studies/table1_fresh_mountaincar_settle.yaml
name: table1_fresh_mountaincar_settle
record: ../results/table1_fresh_mountaincar_settle   # the committed trials.csv and report.md
description: MountainCar-v0 Table 1 on fresh seeds 600-609, trailing window (t - 50, t]; the wide-Box configs with a learning rate that decays to 0, PPO and A2C.
trials:
  - config: configs/mountaincar_ppo_dqn_linear_wide_settle.yaml
    seeds: [600, 601, 602, 603, 604, 605, 606, 607, 608, 609]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
  - config: configs/mountaincar_a2c_dqn_linear_wide_settle.yaml
    seeds: [600, 601, 602, 603, 604, 605, 606, 607, 608, 609]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
