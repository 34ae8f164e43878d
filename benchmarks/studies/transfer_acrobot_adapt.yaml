kind: transfer
name: transfer_acrobot_adapt
description: >
  The probe top with the cheap adaptation (the CartPole study's settings: 200
  candidates from its own policy, std = 1 x its own, 2 screening episodes, then the repair) on every
  held-out Acrobot member x seeds 10-15, budget 20 000; and the same with an untrained top (the
  control; docs/factory.md section 7); then with the exact screening cut. One trial = one member x seed (benchmarks/transfer_adapt.py).
results: transfer_acrobot_heldout/race_adapt
command: [benchmarks/transfer_adapt.py, --config, configs/transfer/acrobot_conditioned_probe.yaml, "{tops}",
          --seeds, "{seed}", --members, "{member}", --sigma-mult, "{sm}", --screen, "2", --budget, "20000",
          --fallback, "{cut}", --out, "{results}"]
variants:
  probe: {tops: &probe [--tops, benchmarks/results/transfer_acrobot_heldout/probe], sm: "1", cut: [],
          dir: k200_sm1_scr2_b20000_fb}
  untrained: {tops: [--untrained], sm: "1", cut: [], dir: untrained_k200_sm1_scr2_b20000_fb}
  # the exact screening cut (Adapt.cut, 101 steps): sm 0.5 chosen on seeds 0-2 (transfer_acrobot_adapt_tune.yaml),
  # sm 1 (the setting above plus the cut) beside it
  probe_cut_sm0.5: {tops: *probe, sm: "0.5", cut: [--cut], dir: k200_sm0.5_scr2_b20000_fb_cut}
  probe_cut: {tops: *probe, sm: "1", cut: [--cut], dir: k200_sm1_scr2_b20000_fb_cut}
  untrained_cut_sm0.5: {tops: [--untrained], sm: "0.5", cut: [--cut], dir: untrained_k200_sm0.5_scr2_b20000_fb_cut}
axes:
  seed: [10, 11, 12, 13, 14, 15]
  member: [acro-flip-cos2-far-tip, acro-flip-sines-light-tip, acro-flip-spin2-light-base, acro-flip-spins, acro-mirror, acro-reversed-cos1-loose, acro-reversed-spin2, acro-short-base]
outputs: ["{dir}/{member}_seed{seed}.json"]
expect: {budget: 20000, adapt.candidates: 200, adapt.fallback: true}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
