kind: transfer
name: transfer_cartpole_equivariant_tops
description: >
  The equivariant probe top on the hard CartPole family (configs/transfer/factory_conditioned_equivariant.yaml:
  the probe top whose read signs multiply the leaf's input weights), 2 750 meta-steps on the 11 training
  members as the probe tops of transfer_heldout_tops.yaml, each scored zero-shot on every member with leaves
  of another seed (docs/record/families.md). Fresh seeds 700-705 (never used before; nothing is tuned);
  seeds 0-2 are the middles on which transfer_three_tier_tune.yaml tunes its third tier.
  One trial = one top (study function transfer-tops), about a minute of one core.
  rein2 study run benchmarks/studies/transfer_cartpole_equivariant_tops.yaml --results benchmarks/results --workers 2
results: transfer_cartpole_equivariant
run: transfer-tops
args: {config: configs/transfer/factory_conditioned_equivariant.yaml, seeds: ["{seed}"], meta_steps: 2750,
       variant: equivariant, out: "{results}"}
axes:
  seed: [0, 1, 2, 700, 701, 702, 703, 704, 705]
outputs: ["equivariant/seed{seed}.json", "equivariant/models/seed{seed}.zip"]
expect: {meta_steps: 2750}
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved, pre-training steps: pretrain_inner_steps}
