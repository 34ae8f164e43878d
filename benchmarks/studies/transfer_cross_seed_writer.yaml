kind: transfer
name: transfer_cross_seed_writer
description: >
  The behaviour-writer top across seeds: three PPO tops (top seeds 0-2) each trained 256 meta-steps on leaves
  of seeds 0-2 and then writing its behaviour into the leaves of 18 seeds never used before (800-817), on the
  paper's random 1 % of the [64, 64] Q-net and on the random 5 % the tuning study chose
  (transfer_cross_seed_writer_tune.yaml; study function cross-seed-writer; docs/record/transfer.md, "A top
  that writes a behaviour"). Each test leaf also gets the previous test seed's offsets (the transplant).
  rein2 study run benchmarks/studies/transfer_cross_seed_writer.yaml --results benchmarks/results --workers 2
results: cross_seed/writer
run: cross-seed-writer
args: {config: configs/cartpole_ppo_dqn.yaml, fraction: "{fraction}", train_seeds: [0, 1, 2],
       test_seeds: [800, 801, 802, 803, 804, 805, 806, 807, 808, 809, 810, 811, 812, 813, 814, 815, 816, 817],
       meta_steps: 256, top_seed: "{top_seed}", variant: "fraction{fraction}_top{top_seed}", out: "{results}"}
axes:
  fraction: [0.05, 0.01]
  top_seed: [0, 1, 2]
outputs: ["fraction{fraction}_top{top_seed}.json"]
fields: {subset size: subset_size, solved: solved, transplants solved: transplant_solved, top's inner steps: train_inner_steps}
