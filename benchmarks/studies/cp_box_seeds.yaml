# Is the +-2 Box better than +-1 for CartPole PPO, or was held-out seed 10 luck? Both Boxes on ten seeds no
# run had used (23-32; the fresh-seed confirmation used 20-22), the paper's 2 500 meta-steps. Nothing here
# was tuned: the configs are the bundled ones as they are.
#   rein2 study run benchmarks/studies/cp_box_seeds.yaml --workers 2
name: cp_box_seeds
record: ../results/cp_box_seeds   # the committed trials.csv and report.md (docs/guide/studies.md)
description: CartPole PPO linear, action Box +-1 vs +-2 (the bundled configs), ten fresh seeds 23-32.
trials:
  - config: configs/cartpole_ppo_dqn_linear_best.yaml
    seeds: [23, 24, 25, 26, 27, 28, 29, 30, 31, 32]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
  - config: configs/cartpole_ppo_dqn_linear_wide_best.yaml
    seeds: [23, 24, 25, 26, 27, 28, 29, 30, 31, 32]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
  # The +-1 Box with the +-2 config's 100-episode re-checks (selection only: the same generated agents as
  # the +-1 runs above), on the same ten seeds and on 20-22 (where the +-2 config ran in
  # confirm_fresh_seeds.yaml). Added after seed 26 of the +-1 runs generated solvers from meta-step ~1 000
  # on but prepared 370.8: its tracker had kept an earlier agent that re-checked 500 on 20 episodes.
  - config: configs/cartpole_ppo_dqn_linear_best.yaml
    seeds: [20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      recheck100: {evaluation.recheck_episodes: 100}
