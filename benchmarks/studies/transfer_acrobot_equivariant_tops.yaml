kind: transfer
name: transfer_acrobot_equivariant_tops
description: >
  The equivariant probe top on the Acrobot family (configs/transfer/acrobot_conditioned_equivariant.yaml: the
  probe top whose read signs multiply the leaf's input weights, the top seeing only the probe's magnitudes),
  3 000 meta-steps on the 12 training members as the probe tops of transfer_acrobot_tops.yaml, each scored
  zero-shot on every member with leaves of another seed
  (docs/record/families.md, "The Acrobot family"). Seeds 0-2 look for faults before any fresh run (nothing
  is tuned); seeds 700-705 were never used before. One trial = one top (study function transfer-tops); its
  zip (<variant>/models/seed<S>.zip) is what the race starts from.
  rein2 study run benchmarks/studies/transfer_acrobot_equivariant_tops.yaml --results benchmarks/results --workers 2
results: transfer_acrobot_equivariant
run: transfer-tops
args: {config: configs/transfer/acrobot_conditioned_equivariant.yaml, seeds: ["{seed}"], meta_steps: 3000,
       variant: equivariant, out: "{results}"}
axes:
  seed: [0, 1, 2, 700, 701, 702, 703, 704, 705]
outputs: ["equivariant/seed{seed}.json", "equivariant/models/seed{seed}.zip"]
expect: {meta_steps: 3000}
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved, pre-training steps: pretrain_inner_steps}
