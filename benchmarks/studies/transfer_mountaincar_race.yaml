kind: transfer
name: transfer_mountaincar_race
description: >
  The race on new MountainCar tasks for the probe tops of transfer_mountaincar_tops.yaml: every held-out
  member x fresh seed 700-705, budget 20 000 inner steps on the new task, to a first agent confirmed >= -110
  on 100 fresh episodes; zero-shot (the probe's 10 steps), then the Acrobot probe top's adaptation setting
  with the exact screening cut at 111 steps (200 candidates, std 0.5 x the policy's, 2 screening episodes,
  the repair as fallback; not tuned on MountainCar). One trial = one member x seed (study function
  transfer-adapt); it needs that seed's top, from the tops study under the same --results.
  rein2 study run benchmarks/studies/transfer_mountaincar_race.yaml --results benchmarks/results --workers 2
results: transfer_mountaincar/race
run: transfer-adapt
args: {config: configs/transfer/mountaincar_conditioned_probe.yaml, tops: "{results}/../probe",
       seeds: ["{seed}"], members: ["{member}"], sigma_mult: 0.5, screen: 2, budget: 20000, fallback: true,
       cut: true, out: "{results}/probe"}
axes:
  seed: [700, 701, 702, 703, 704, 705]
  member: [mc-flip-both, mc-flip-position-strong, mc-flip-velocity-very-strong-very-heavy, mc-reversed-flip-both-very-light, mc-reversed-flip-velocity, mc-reversed-strong, mc-very-strong]
outputs: ["probe/k200_sm0.5_scr2_b20000_fb_cut/{member}_seed{seed}.json"]
expect: {budget: 20000, adapt.candidates: 200, adapt.fallback: true}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
