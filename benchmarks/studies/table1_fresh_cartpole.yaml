# Table 1, CartPole-v1, on ten FRESH seeds 100-109 (never used for tuning or for any earlier choice:
# 0-2 tuned, 10-12, 20-32 and 40-47 informed choices). Each bundled best config beside its paper-faithful
# twin, PPO and A2C rows, paper budget. The window ends at t: (t - 50, t] (no look-ahead); the report
# also reads the centred [t - 25, t + 25) figure from the trial CSVs as a second column, and gives each
# cell's mean with a 95 % bootstrap interval and a verdict against the paper's cell.
# One trial (2 500 meta-steps) measured 80-230 s on a shared 2-core machine (wall s in its report.md).
#   nice -n 10 rein2 study run benchmarks/studies/table1_fresh_cartpole.yaml --workers 1
#   rein2 study report benchmarks/studies/table1_fresh_cartpole.yaml
name: table1_fresh_cartpole
record: ../results/table1_fresh_cartpole   # the committed trials.csv and report.md (docs/guide/studies.md)
description: CartPole-v1 Table 1 on fresh seeds 100-109, trailing window (t - 50, t]; best configs and their paper-faithful twins, PPO and A2C.
trials:
  - config: configs/cartpole_ppo_dqn_linear_amsgrad_best.yaml
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    window_kind: trailing
  - config: configs/cartpole_a2c_dqn_linear_best.yaml
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    window_kind: trailing
  - config: configs/cartpole_ppo_dqn.yaml
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    window_kind: trailing
  - config: configs/cartpole_a2c_dqn.yaml
    seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    window_kind: trailing
