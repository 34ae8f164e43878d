kind: transfer
name: transfer_mountaincar_tune
description: >
  The probe top on the MountainCar family (configs/transfer/mountaincar_conditioned_probe.yaml), trained on
  the 11 training members, each top scored zero-shot on every member with leaves of another seed
  (docs/record/families.md, "The MountainCar family"). Tuning, seeds 0-2: 3 000 against 12 000 meta-steps.
  One trial = one top (study function transfer-tops), 15-60 s of one core.
  rein2 study run benchmarks/studies/transfer_mountaincar_tune.yaml --results benchmarks/results --workers 2
results: transfer_mountaincar_tune
run: transfer-tops
args: {config: configs/transfer/mountaincar_conditioned_probe.yaml, seeds: ["{seed}"], meta_steps: "{steps}",
       variant: "{name}", out: "{results}"}
variants:
  probe: {steps: "3000", name: probe}
  probe_12000: {steps: "12000", name: probe_12000}
axes:
  seed: [0, 1, 2]
outputs: ["{name}/seed{seed}.json", "{name}/models/seed{seed}.zip"]
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved, pre-training steps: pretrain_inner_steps}
