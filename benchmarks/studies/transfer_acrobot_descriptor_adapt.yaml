kind: transfer
name: transfer_acrobot_descriptor_adapt
description: >
  The privileged descriptor top of transfer_acrobot_descriptor_tops.yaml in the race on every held-out
  Acrobot member x seeds 10-15, budget 20 000: zero-shot, then the adaptation with the settings tuned
  for the probe top on seeds 0-2 (200 candidates from its own policy, std 0.5 x its own, 2 screening
  episodes with the exact cut, then the repair), as transfer_acrobot_adapt.yaml's probe_cut_sm0.5
  variant (docs/record/families.md, "The Acrobot family"). The descriptor costs no inner step. One
  trial = one member x seed (study function transfer-adapt).
results: transfer_acrobot_heldout/race_adapt_descriptor
run: transfer-adapt
args: {config: configs/transfer/acrobot_conditioned_descriptor.yaml,
       tops: benchmarks/results/transfer_acrobot_heldout/descriptor, seeds: ["{seed}"], members: ["{member}"],
       sigma_mult: 0.5, screen: 2, budget: 20000, fallback: true, cut: true, out: "{results}"}
axes:
  seed: [10, 11, 12, 13, 14, 15]
  member: [acro-flip-cos2-far-tip, acro-flip-sines-light-tip, acro-flip-spin2-light-base, acro-flip-spins, acro-mirror, acro-reversed-cos1-loose, acro-reversed-spin2, acro-short-base]
outputs: ["k200_sm0.5_scr2_b20000_fb_cut/{member}_seed{seed}.json"]
expect: {budget: 20000, adapt.candidates: 200, adapt.fallback: true, adapt.cut: true}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
