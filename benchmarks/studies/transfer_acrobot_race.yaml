kind: transfer
name: transfer_acrobot_race
description: >
  The race on new Acrobot tasks: every held-out member x seeds 10-15, budget 20 000 inner steps on the
  new task, to a first agent confirmed >= -100 on 100 fresh episodes: the probe top of that seed, the
  untrained top, two-tier REIN-2 from scratch (docs/record/families.md, "The Acrobot family"). One
  trial = one seed's 8 members (study function transfer-race); it needs transfer_acrobot_tops.yaml's
  top of that seed.
results: transfer_acrobot_heldout/race
run: transfer-race
args: {seeds: ["{seed}"], budget: 20000, tops: benchmarks/results/transfer_acrobot_heldout,
       probe_config: configs/transfer/acrobot_conditioned_probe.yaml, descriptor_config: null,
       out: "{results}"}
axes:
  seed: [10, 11, 12, 13, 14, 15]
outputs: ["acro-flip-cos2-far-tip_seed{seed}.json", "acro-flip-sines-light-tip_seed{seed}.json", "acro-flip-spin2-light-base_seed{seed}.json", "acro-flip-spins_seed{seed}.json", "acro-mirror_seed{seed}.json", "acro-reversed-cos1-loose_seed{seed}.json", "acro-reversed-spin2_seed{seed}.json", "acro-short-base_seed{seed}.json"]
expect: {budget: 20000}
report: {run: transfer-report, args: {root: benchmarks/results/transfer_acrobot_heldout, race: "{results}",
                                    members: [probe]}}
