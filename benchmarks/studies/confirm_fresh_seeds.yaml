# The three configs that meet the paper's Table 1 on the held-out seeds 10-12, once more on seeds 20, 21, 22:
# seeds no run of this project had used before (neither for tuning nor for choosing between variants on
# 10-12). Paper budgets and snapshots, as in the table1_<env> studies. MountainCar first: the long pole.
#   rein2 study run benchmarks/studies/confirm_fresh_seeds.yaml --workers 2
name: confirm_fresh_seeds
record: ../results/confirm_fresh_seeds   # the committed trials.csv and report.md (docs/guide/studies.md)
description: The goal-meeting configs (CartPole PPO wide, Acrobot PPO linear, MountainCar A2C wide) on fresh seeds 20-22.
trials:
  - config: configs/mountaincar_a2c_dqn_linear_wide_best.yaml
    seeds: [20, 21, 22]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
  - config: configs/acrobot_ppo_dqn_linear_best.yaml
    seeds: [20, 21, 22]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
  - config: configs/cartpole_ppo_dqn_linear_wide_best.yaml
    seeds: [20, 21, 22]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
