kind: transfer
name: transfer_acrobot_tops
description: >
  The conditioned probe top on the Acrobot family (AcrobotFamily-v0, 12 training
  members), held-out seeds 10-15 (3 000 meta-steps), each scored zero-shot on every member with
  leaves of another seed (docs/record/families.md, "The Acrobot family"). One trial = one top
  (study function transfer-tops); its zip (probe/models/seed<S>.zip) is what the race starts from.
results: transfer_acrobot_heldout
run: transfer-tops
args: {config: configs/transfer/acrobot_conditioned_probe.yaml, seeds: ["{seed}"], meta_steps: 3000,
       variant: probe, out: "{results}"}
axes:
  seed: [10, 11, 12, 13, 14, 15]
outputs: ["probe/seed{seed}.json", "probe/models/seed{seed}.zip"]
expect: {meta_steps: 3000}
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved, pre-training steps: pretrain_inner_steps}
report: {run: transfer-report, args: {root: "{results}", race: "{results}/race", members: [probe]}}
