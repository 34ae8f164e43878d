kind: transfer
name: transfer_mountaincar_tops
description: >
  The probe top on the MountainCar family (configs/transfer/mountaincar_conditioned_probe.yaml), trained on
  the 11 training members, each top scored zero-shot on every member with leaves of another seed
  (docs/record/families.md, "The MountainCar family"). Fresh seeds 700-705 (never used before;
  the length, 3 000 meta-steps, was chosen on seeds 0-2 in transfer_mountaincar_tune.yaml). One trial = one top (study function transfer-tops),
  15-60 s of one core.
  rein2 study run benchmarks/studies/transfer_mountaincar_tops.yaml --results benchmarks/results --workers 2
results: transfer_mountaincar
run: transfer-tops
args: {config: configs/transfer/mountaincar_conditioned_probe.yaml, seeds: ["{seed}"], meta_steps: 3000,
       variant: probe, out: "{results}"}
axes:
  seed: [700, 701, 702, 703, 704, 705]
outputs: ["probe/seed{seed}.json", "probe/models/seed{seed}.zip"]
expect: {meta_steps: 3000}
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved, pre-training steps: pretrain_inner_steps}
