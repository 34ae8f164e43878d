kind: transfer
name: transfer_acrobot_equivariant_race
description: >
  The race on new Acrobot tasks for the tops of transfer_acrobot_equivariant_tops.yaml: every held-out member
  x seed, budget 20 000 inner steps on the new task, to a first agent confirmed >= -100 on 100 fresh
  episodes; zero-shot (the probe's 10 steps), then the cheap adaptation with the exact screening cut, the
  Acrobot probe top's best setting (200 candidates, std 0.5 x the policy's, 2 screening episodes, the
  repair as fallback; docs/record/families.md, "The Acrobot family"). One trial = one member x seed
  (study function transfer-adapt); it needs that seed's top, from the tops study under the same --results.
  rein2 study run benchmarks/studies/transfer_acrobot_equivariant_race.yaml --results benchmarks/results --workers 2
results: transfer_acrobot_equivariant/race
run: transfer-adapt
args: {config: configs/transfer/acrobot_conditioned_equivariant.yaml, tops: "{results}/../equivariant",
       seeds: ["{seed}"], members: ["{member}"], sigma_mult: 0.5, screen: 2, budget: 20000, fallback: true,
       cut: true, out: "{results}/equivariant"}
axes:
  seed: [0, 1, 2, 700, 701, 702, 703, 704, 705]
  member: [acro-flip-cos2-far-tip, acro-flip-sines-light-tip, acro-flip-spin2-light-base, acro-flip-spins, acro-mirror, acro-reversed-cos1-loose, acro-reversed-spin2, acro-short-base]
outputs: ["equivariant/k200_sm0.5_scr2_b20000_fb_cut/{member}_seed{seed}.json"]
expect: {budget: 20000, adapt.candidates: 200, adapt.fallback: true}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
