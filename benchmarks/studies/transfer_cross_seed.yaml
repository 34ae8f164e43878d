kind: transfer
name: transfer_cross_seed
description: >
  Cross-seed transfer: a two-tier top trained with seed A (0-2) generates for leaves built with seeds
  10-15 (docs/record/transfer.md, "A top whose action names an agent on every seed"). One trial = one
  training seed of one config (study function cross-seed).
results: cross_seed
run: cross-seed
args: {config: "{config}", train_seeds: ["{seed}"], test_seeds: [10, 11, 12, 13, 14, 15],
       meta_steps: "{meta_steps}", out: "{results}"}
variants:
  cartpole_ppo_dqn_linear_wide_best: {config: configs/cartpole_ppo_dqn_linear_wide_best.yaml, meta_steps: "600"}
  cartpole_ppo_dqn_best: {config: configs/cartpole_ppo_dqn_best.yaml, meta_steps: "1000"}
axes:
  seed: [0, 1, 2]
outputs: ["{variant}_train{seed}.json"]
fields: {meta-steps: meta_steps, same seed: same_seed, other seeds mean: other_seeds_mean}
