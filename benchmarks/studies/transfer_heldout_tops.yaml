kind: transfer
name: transfer_heldout_tops
description: >
  The conditioned tops on held-out seeds 10-15 (2 750 meta-steps), each scored zero-shot on every
  member with leaves of another seed (docs/record/transfer.md, "Zero-shot generation, held-out seeds
  10-15 (CartPole)"). One trial = one top (study function transfer-tops); its zip (models/seed<S>.zip)
  is what the race starts from.
results: transfer_heldout
run: transfer-tops
args: {config: "configs/transfer/factory_conditioned_{variant}.yaml", seeds: ["{seed}"], meta_steps: 2750,
       variant: "{variant}", out: "{results}"}
variants: {probe: {}, descriptor: {}}
axes:
  seed: [10, 11, 12, 13, 14, 15]
outputs: ["{variant}/seed{seed}.json", "{variant}/models/seed{seed}.zip"]
expect: {meta_steps: 2750}
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved, pre-training steps: pretrain_inner_steps}
report: {run: transfer-report, args: {root: "{results}", race: "{results}/race"}}
