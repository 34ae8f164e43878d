kind: transfer
name: transfer_heldout_race
description: >
  The race on new tasks: every held-out member x seeds 10-15, budget 20 000 inner steps on the new
  task, the factory side (probe and descriptor tops of that seed, untrained top, two-tier from
  scratch; docs/record/transfer.md, "The race on new tasks (CartPole), paired"). One trial = one
  seed's 8 members (study function transfer-race); it needs transfer_heldout_tops.yaml's tops of that
  seed.
results: transfer_heldout/race
run: transfer-race
args: {seeds: ["{seed}"], budget: 20000, out: "{results}"}
axes:
  seed: [10, 11, 12, 13, 14, 15]
outputs: ["flip-angle-spin_seed{seed}.json", "flip-cart-angle-heavy_seed{seed}.json",
          "flip-speed-spin-jupiter_seed{seed}.json", "long-heavy-pole_seed{seed}.json",
          "mirror_seed{seed}.json", "reversed-angle-long_seed{seed}.json",
          "reversed-spin-weak_seed{seed}.json", "reversed-tiny-strong_seed{seed}.json"]
expect: {budget: 20000}
report: {run: transfer-report, args: {root: benchmarks/results/transfer_heldout, race: "{results}"}}
