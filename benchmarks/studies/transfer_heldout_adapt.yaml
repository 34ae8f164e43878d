kind: transfer
name: transfer_heldout_adapt
description: >
  The probe top with the cheap adaptation on every held-out member x seeds 10-15 (200 candidates from
  its own policy, std = 1 x its own, 2 screening episodes, then the repair), budget 20 000; and the
  same with an untrained top (the control; docs/record/transfer.md, "The race on new tasks (CartPole),
  paired"). One trial = one member x seed (study function transfer-adapt).
results: transfer_heldout/race_adapt
run: transfer-adapt
args: {tops: "{tops}", untrained: "{untrained}", seeds: ["{seed}"], members: ["{member}"], sigma_mult: 1,
       screen: 2, budget: 20000, fallback: true, out: "{results}"}
variants:
  probe: {tops: benchmarks/results/transfer_heldout/probe, untrained: false, dir: k200_sm1_scr2_b20000_fb}
  untrained: {tops: null, untrained: true, dir: untrained_k200_sm1_scr2_b20000_fb}
axes:
  seed: [10, 11, 12, 13, 14, 15]
  member: [flip-angle-spin, flip-cart-angle-heavy, flip-speed-spin-jupiter, long-heavy-pole, mirror,
           reversed-angle-long, reversed-spin-weak, reversed-tiny-strong]
outputs: ["{dir}/{member}_seed{seed}.json"]
expect: {budget: 20000, adapt.candidates: 200, adapt.fallback: true}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
report: {run: transfer-paired}
