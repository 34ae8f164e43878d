kind: transfer
name: transfer_cross_seed_writer_400
description: >
  The behaviour-writer top of transfer_cross_seed_writer.yaml with 400 writer steps instead of 200 (chosen on
  seeds 0-2: with the fixed rule of cross-seed-reach on a random 5 %, 200 steps left seed 2 at 473.0, 400 gave
  500.0 on seeds 0, 1 and 2). Variant tune: tops trained on leaves of seed 0, written into leaves of seeds 1
  and 2; variant fresh: tops trained on leaves of seeds 0-2, written into leaves of seeds 800-817. Top seeds
  0-2 first, then 3-5 (study function cross-seed-writer; docs/record/transfer.md, "A top that writes a
  behaviour").
  rein2 study run benchmarks/studies/transfer_cross_seed_writer_400.yaml --results benchmarks/results --workers 2
results: cross_seed/writer_400
run: cross-seed-writer
args: {config: configs/cartpole_ppo_dqn.yaml, fraction: 0.05, train_seeds: "{train}", test_seeds: "{test}",
       meta_steps: 256, top_seed: "{top_seed}", writer: {iterations: 400}, variant: "{name}_top{top_seed}",
       out: "{results}"}
variants:
  tune: {train: [0], test: [1, 2], name: tune}
  fresh: {train: [0, 1, 2], test: [800, 801, 802, 803, 804, 805, 806, 807, 808, 809, 810, 811, 812, 813, 814,
                                   815, 816, 817], name: fresh}
axes:
  top_seed: [0, 1, 2, 3, 4, 5]
outputs: ["{name}_top{top_seed}.json"]
fields: {solved: solved, at 500: perfect, transplants solved: transplant_solved, top's inner steps: train_inner_steps}
