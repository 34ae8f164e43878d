kind: transfer
name: transfer_acrobot_adapt_tune
description: >
  On Acrobot, the adaptation with and without the exact screening cut
  (Adapt.cut: a screening episode stops at 101 steps, past which it cannot reach -100), tuned on
  seeds 0-2 only with transfer_acrobot_tune.yaml's tops, every held-out member, budget 2 000 (the
  target's), no repair. nocut is the committed held-out setting (CartPole's choice, sm1_scr2).
results: transfer_acrobot_tune/race_adapt
run: transfer-adapt
args: {config: configs/transfer/acrobot_conditioned_probe.yaml,
       tops: benchmarks/results/transfer_acrobot_tune/probe_linear, seeds: ["{seed}"], members: ["{member}"],
       sigma_mult: "{sm}", screen: "{screen}", budget: 2000, cut: "{cut}", out: "{results}"}
variants:
  nocut_sm1_scr2: {sm: "1", screen: "2", cut: false, dir: k200_sm1_scr2_b2000}
  cut_sm1_scr2: {sm: "1", screen: "2", cut: true, dir: k200_sm1_scr2_b2000_cut}
  cut_sm1_scr1: {sm: "1", screen: "1", cut: true, dir: k200_sm1_scr1_b2000_cut}
  cut_sm1_scr3: {sm: "1", screen: "3", cut: true, dir: k200_sm1_scr3_b2000_cut}
  cut_sm2_scr2: {sm: "2", screen: "2", cut: true, dir: k200_sm2_scr2_b2000_cut}
  cut_sm0.5_scr2: {sm: "0.5", screen: "2", cut: true, dir: k200_sm0.5_scr2_b2000_cut}
axes:
  seed: [0, 1, 2]
  member: [acro-flip-cos2-far-tip, acro-flip-sines-light-tip, acro-flip-spin2-light-base, acro-flip-spins, acro-mirror, acro-reversed-cos1-loose, acro-reversed-spin2, acro-short-base]
outputs: ["{dir}/{member}_seed{seed}.json"]
expect: {budget: 2000, adapt.candidates: 200, adapt.fallback: false}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
