kind: transfer
name: transfer_tune_c3
description: >
  The tuning tops of transfer_tune.yaml's probe_linear retrained and saved (seeds
  0-2, 1 650 meta-steps): the starting points of transfer_adapt_tune.yaml. One trial = one top.
results: transfer_tune_c3
run: transfer-tops
args: {config: configs/transfer/factory_conditioned_probe.yaml, seeds: ["{seed}"], meta_steps: 1650, top_arch: "",
       variant: probe_linear, out: "{results}"}
axes:
  seed: [0, 1, 2]
outputs: ["probe_linear/seed{seed}.json", "probe_linear/models/seed{seed}.zip"]
expect: {meta_steps: 1650}
fields: {held-out mean: held_out_mean, held-out solved: held_out_solved}
