kind: transfer
name: transfer_tune
description: >
  Tuning of the conditioned tops on seeds 0-2 only (1 650 meta-steps = 150 per training member;
  docs/record/transfer.md, "What we tried"). One trial = one top (study function transfer-tops).
  probe_mlp was stopped after 2 seeds and probe_sign_linear after 1: their other trials read "new".
results: transfer_tune
run: transfer-tops
args: {config: "{config}", seeds: ["{seed}"], meta_steps: 1650, top_arch: "{arch}", context: "{context}",
       variant: "{variant}", out: "{results}"}
variants:
  probe_linear: {config: configs/transfer/factory_conditioned_probe.yaml, arch: "", context: null}
  descriptor_mlp: {config: configs/transfer/factory_conditioned_descriptor.yaml, arch: "64,64", context: null}
  probe_mlp: {config: configs/transfer/factory_conditioned_probe.yaml, arch: "64,64", context: null}
  probe_sign_linear: {config: configs/transfer/factory_conditioned_probe.yaml, arch: "", context: probe_sign}
axes:
  seed: [0, 1, 2]
outputs: ["{variant}/seed{seed}.json"]
expect: {meta_steps: 1650}
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved, pre-training steps: pretrain_inner_steps}
