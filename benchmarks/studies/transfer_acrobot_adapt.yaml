kind: transfer
name: transfer_acrobot_adapt
description: >
  The probe top with the cheap adaptation (the CartPole study's settings: 200 candidates from its own
  policy, std = 1 x its own, 2 screening episodes, then the repair) on every held-out Acrobot member x
  seeds 10-15, budget 20 000; and the same with an untrained top (the control;
  docs/record/families.md, "The Acrobot family"); then with the exact screening cut. One trial = one
  member x seed (study function transfer-adapt).
results: transfer_acrobot_heldout/race_adapt
run: transfer-adapt
args: {config: configs/transfer/acrobot_conditioned_probe.yaml, tops: "{tops}", untrained: "{untrained}",
       seeds: ["{seed}"], members: ["{member}"], sigma_mult: "{sm}", screen: 2, budget: 20000,
       fallback: true, cut: "{cut}", out: "{results}"}
variants:
  probe: {tops: &probe benchmarks/results/transfer_acrobot_heldout/probe, untrained: false, sm: "1", cut: false,
          dir: k200_sm1_scr2_b20000_fb}
  untrained: {tops: null, untrained: true, sm: "1", cut: false, dir: untrained_k200_sm1_scr2_b20000_fb}
  # the exact screening cut (Adapt.cut, 101 steps): sm 0.5 chosen on seeds 0-2 (transfer_acrobot_adapt_tune.yaml),
  # sm 1 (the setting above plus the cut) beside it
  probe_cut_sm0.5: {tops: *probe, untrained: false, sm: "0.5", cut: true, dir: k200_sm0.5_scr2_b20000_fb_cut}
  probe_cut: {tops: *probe, untrained: false, sm: "1", cut: true, dir: k200_sm1_scr2_b20000_fb_cut}
  untrained_cut_sm0.5: {tops: null, untrained: true, sm: "0.5", cut: true,
                        dir: untrained_k200_sm0.5_scr2_b20000_fb_cut}
axes:
  seed: [10, 11, 12, 13, 14, 15]
  member: [acro-flip-cos2-far-tip, acro-flip-sines-light-tip, acro-flip-spin2-light-base, acro-flip-spins, acro-mirror, acro-reversed-cos1-loose, acro-reversed-spin2, acro-short-base]
outputs: ["{dir}/{member}_seed{seed}.json"]
expect: {budget: 20000, adapt.candidates: 200, adapt.fallback: true}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
