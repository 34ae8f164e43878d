kind: transfer
name: transfer_cross_seed_reach
description: >
  What the paper's formulation lets a generator reach on each leaf seed: the first-order least-squares
  offsets toward a fixed CartPole controller, computed per seed with the whole initial network known
  (study function cross-seed-reach; docs/record/transfer.md, "A top whose action names an agent on every
  seed"), on the paper's random 1 % of a [64, 64] net and on a random 20 %, leaf seeds 0-2 and 10-15.
results: cross_seed/reach
run: cross-seed-reach
args: {config: configs/cartpole_ppo_dqn.yaml, seeds: [0, 1, 2, 10, 11, 12, 13, 14, 15],
       fractions: ["{fraction}"], kappas: [0.3, 1.0], out: "{results}"}
axes:
  fraction: [0.01, 0.2]
outputs: ["fraction{fraction}.json"]
fields: {subset size: subset_size, solved: solved}
