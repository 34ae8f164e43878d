kind: transfer
name: transfer_acrobot_tune
description: >
  Tuning the Acrobot conditioned probe top (seeds 0-2 only; 3 000 meta-steps), each scored zero-shot
  on every member with leaves of another seed (docs/record/families.md, "The Acrobot family"). Seed 0
  is committed; seeds 1-2 were stopped for time. One trial = one top (study function transfer-tops).
results: transfer_acrobot_tune
run: transfer-tops
args: {config: configs/transfer/acrobot_conditioned_probe.yaml, seeds: ["{seed}"], meta_steps: 3000,
       variant: probe_linear, out: "{results}"}
axes:
  seed: [0, 1, 2]
outputs: ["probe_linear/seed{seed}.json"]
expect: {meta_steps: 3000}
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved, pre-training steps: pretrain_inner_steps}
