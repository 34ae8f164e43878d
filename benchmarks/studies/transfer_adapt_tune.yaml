kind: transfer
name: transfer_adapt_tune
description: >
  Tuning the cheap adaptation on seeds 0-2 only (budget 2 000, K = 200
  candidates, no repair): every setting tried, the chosen one sm1_scr2 (std = 1 x the policy's,
  2 screening episodes), and the untrained-top control. Needs transfer_tune_c3.yaml's tops. One
  trial = one member x seed (study function transfer-adapt).
results: transfer_adapt_tune
run: transfer-adapt
args: {tops: "{tops}", untrained: "{untrained}", seeds: ["{seed}"], members: ["{member}"], sigma_mult: "{sm}",
       sigma_abs: "{abs}", screen: "{screen}", budget: 2000, out: "{results}"}
variants:
  sm1_scr2: {tops: &tops benchmarks/results/transfer_tune_c3/probe_linear, untrained: false, sm: "1", abs: null,
             screen: "2", dir: k200_sm1_scr2_b2000}
  sm1_scr1: {tops: *tops, untrained: false, sm: "1", abs: null, screen: "1", dir: k200_sm1_scr1_b2000}
  sm1_scr3: {tops: *tops, untrained: false, sm: "1", abs: null, screen: "3", dir: k200_sm1_scr3_b2000}
  sm0.5_scr3: {tops: *tops, untrained: false, sm: "0.5", abs: null, screen: "3", dir: k200_sm0.5_scr3_b2000}
  sm1.5_scr2: {tops: *tops, untrained: false, sm: "1.5", abs: null, screen: "2", dir: k200_sm1.5_scr2_b2000}
  sm2_scr2: {tops: *tops, untrained: false, sm: "2", abs: null, screen: "2", dir: k200_sm2_scr2_b2000}
  sm2_scr3: {tops: *tops, untrained: false, sm: "2", abs: null, screen: "3", dir: k200_sm2_scr3_b2000}
  abs0.1_scr3: {tops: *tops, untrained: false, sm: "1", abs: "0.1", screen: "3", dir: k200_abs0.1_scr3_b2000}
  untrained_sm1_scr3: {tops: null, untrained: true, sm: "1", abs: null, screen: "3",
                       dir: untrained_k200_sm1_scr3_b2000}
axes:
  seed: [0, 1, 2]
  member: [flip-angle-spin, flip-cart-angle-heavy, flip-speed-spin-jupiter, long-heavy-pole, mirror,
           reversed-angle-long, reversed-spin-weak, reversed-tiny-strong]
outputs: ["{dir}/{member}_seed{seed}.json"]
expect: {budget: 2000, adapt.candidates: 200, adapt.fallback: false}
fields: {steps: steps, how: how, zero-shot: zero_shot_score}
