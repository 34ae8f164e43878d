kind: transfer
name: transfer_acrobot_descriptor_tops
description: >
  The privileged setting on the Acrobot family: the descriptor top
  (configs/transfer/acrobot_conditioned_descriptor.yaml, the CartPole descriptor top's design, not
  tuned on Acrobot), held-out seeds 10-15, 3 000 meta-steps as the probe tops of
  transfer_acrobot_tops.yaml, each scored zero-shot on every member with leaves of another seed
  (docs/record/families.md, "The Acrobot family"). One trial = one top (study function transfer-tops).
results: transfer_acrobot_heldout
run: transfer-tops
args: {config: configs/transfer/acrobot_conditioned_descriptor.yaml, seeds: ["{seed}"], meta_steps: 3000,
       variant: descriptor, out: "{results}"}
axes:
  seed: [10, 11, 12, 13, 14, 15]
outputs: ["descriptor/seed{seed}.json", "descriptor/models/seed{seed}.zip"]
expect: {meta_steps: 3000}
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved, pre-training steps: pretrain_inner_steps}
report: {run: transfer-report, args: {root: "{results}", members: [probe, descriptor]}}
