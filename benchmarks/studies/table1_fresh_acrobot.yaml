# Table 1, Acrobot-v1, on ten FRESH seeds 100-109 (never used for tuning or for any earlier choice:
# 0-2 tuned, 10-12, 20-32 and 40-47 informed choices). Each bundled best config beside its paper-faithful
# twin, PPO and A2C rows, paper budget (10 000 meta-steps; snapshots 700 / 3 500 / 10 000). The window ends at t: (t - 50, t] (no look-ahead);
# the report adds the centred figure from the trial CSVs, a 95 % bootstrap interval and a verdict per cell.
# Sized from measured walls (wall s in its report.md): ~50 min a seed for the four configs.
# Run it trial by trial at low priority; every finished trial's JSON/CSV is committed, so it resumes:
#   nice -n 10 rein2 study run benchmarks/studies/table1_fresh_acrobot.yaml --workers 1
#   rein2 study report benchmarks/studies/table1_fresh_acrobot.yaml
name: table1_fresh_acrobot
record: ../results/table1_fresh_acrobot   # the committed trials.csv and report.md (docs/guide/studies.md)
description: Acrobot-v1 Table 1 on fresh seeds 100-109, trailing window (t - 50, t]; best configs and their paper-faithful twins, PPO and A2C.
trials:
  - config: configs/acrobot_ppo_dqn_linear_best.yaml
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
    window_kind: trailing
  - config: configs/acrobot_a2c_dqn_linear_best.yaml
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
    window_kind: trailing
  - config: configs/acrobot_ppo_dqn.yaml   # paper-faithful
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
    window_kind: trailing
  - config: configs/acrobot_a2c_dqn.yaml   # paper-faithful
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
    window_kind: trailing
