kind: transfer
name: transfer_acrobot_adapt
description: >
  Issue 22 item 6, the probe top with the cheap adaptation (the CartPole study's settings: 200
  candidates from its own policy, std = 1 x its own, 2 screening episodes, then the repair) on every
  held-out Acrobot member x seeds 10-15, budget 20 000; and the same with an untrained top (the
  control; docs/factory.md section 7). One trial = one member x seed (benchmarks/transfer_adapt.py).
results: transfer_acrobot_heldout/race_adapt
command: [benchmarks/transfer_adapt.py, --config, configs/transfer/acrobot_conditioned_probe.yaml, "{tops}",
          --seeds, "{seed}", --members, "{member}", --sigma-mult, "1", --screen, "2", --budget, "20000",
          --fallback, --out, "{results}"]
variants:
  probe: {tops: [--tops, benchmarks/results/transfer_acrobot_heldout/probe], dir: k200_sm1_scr2_b20000_fb}
  untrained: {tops: [--untrained], dir: untrained_k200_sm1_scr2_b20000_fb}
axes:
  seed: [10, 11, 12, 13, 14, 15]
  member: [acro-flip-cos2-far-tip, acro-flip-sines-light-tip, acro-flip-spin2-light-base, acro-flip-spins, acro-mirror, acro-reversed-cos1-loose, acro-reversed-spin2, acro-short-base]
outputs: ["{dir}/{member}_seed{seed}.json"]
expect: {budget: 20000, adapt.candidates: 200, adapt.fallback: true}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
