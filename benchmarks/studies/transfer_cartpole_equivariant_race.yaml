kind: transfer
name: transfer_cartpole_equivariant_race
description: >
  The race on new CartPole tasks for the tops of transfer_cartpole_equivariant_tops.yaml: every held-out
  member of the hard family x seed, budget 20 000 inner steps on the new task, to a first agent confirmed
  >= 475 on 100 fresh episodes; zero-shot (the probe's 10 steps), then the CartPole probe top's adaptation
  (200 candidates, std 1 x the policy's, 2 screening episodes, the repair as fallback; docs/record/families.md).
  One trial = one member x seed (study function transfer-adapt); it needs that seed's top, from the tops
  study under the same --results.
  rein2 study run benchmarks/studies/transfer_cartpole_equivariant_race.yaml --results benchmarks/results --workers 2
results: transfer_cartpole_equivariant/race
run: transfer-adapt
args: {config: configs/transfer/factory_conditioned_equivariant.yaml, tops: "{results}/../equivariant",
       seeds: ["{seed}"], members: ["{member}"], sigma_mult: 1.0, screen: 2, budget: 20000, fallback: true,
       out: "{results}/equivariant"}
axes:
  seed: [700, 701, 702, 703, 704, 705]
  member: [flip-angle-spin, flip-cart-angle-heavy, flip-speed-spin-jupiter, long-heavy-pole, mirror, reversed-angle-long, reversed-spin-weak, reversed-tiny-strong]
outputs: ["equivariant/k200_sm1_scr2_b20000_fb/{member}_seed{seed}.json"]
expect: {budget: 20000, adapt.candidates: 200, adapt.fallback: true}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
