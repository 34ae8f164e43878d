# Table 1, MountainCar-v0, on ten FRESH seeds 100-109 (never used for tuning or for any earlier choice:
# 0-2 tuned, 10-12, 20-32 and 40-47 informed choices). Each bundled best config beside its paper-faithful
# twin, PPO and A2C rows, paper budget (150 000 meta-steps; snapshots 250 / 70 000 / 150 000). The window ends at t: (t - 50, t] (no look-ahead);
# the report adds the centred figure from the trial CSVs, a 95 % bootstrap interval and a verdict per cell.
# Sized from measured walls (wall s in its report.md): ~95 min a seed for the five configs.
# Run it trial by trial at low priority; every finished trial's JSON/CSV is committed, so it resumes:
#   nice -n 10 rein2 study run benchmarks/studies/table1_fresh_mountaincar.yaml --workers 1
#   rein2 study report benchmarks/studies/table1_fresh_mountaincar.yaml
name: table1_fresh_mountaincar
record: ../results/table1_fresh_mountaincar   # the committed trials.csv and report.md (docs/guide/studies.md)
description: MountainCar-v0 Table 1 on fresh seeds 100-109, trailing window (t - 50, t]; best configs and their paper-faithful twins, PPO and A2C.
trials:
  - config: configs/mountaincar_a2c_dqn_linear_wide_best.yaml   # the A2C best: every held-out cell, 3 solvers
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
  - config: configs/mountaincar_ppo_dqn_linear_best.yaml   # PPO: every held-out cell, no solver
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
  - config: configs/mountaincar_ppo_dqn_linear_wide_best.yaml   # PPO: 3 solvers, short at 250
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
  - config: configs/mountaincar_ppo_dqn.yaml   # paper-faithful
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
  - config: configs/mountaincar_a2c_dqn.yaml   # paper-faithful
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
