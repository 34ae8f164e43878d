kind: transfer
name: transfer_three_tier
description: >
  A third tier over the family tops (study function three-tier-families, docs/record/factory.md,
  "Three tiers over the task families"): a PPO top whose action is one offset per output of each family's
  two-tier conditioned top (the middles: the CartPole and Acrobot equivariant tops, the MountainCar probe
  top), added to that middle's output bias in units of its policy std; rewarded with the mean over families
  of the training members' normalised scores (3 episodes each). Then every held-out member races
  (budget 20 000, each family's own adaptation setting) under the middle alone and under the middle with
  the top's offsets, paired. Fresh seeds 700-705 with the setting chosen on seeds 0-2
  (transfer_three_tier_tune.yaml: the loud top, std 1 and offsets of 1 std, tied with the quietest at 64 of
  69 pairs and chosen as the one whose offsets move most; the tie rule was set before these seeds ran).
  It needs the middles of seeds 700-705 under the same --results (transfer_cartpole_equivariant_tops.yaml,
  transfer_acrobot_equivariant_tops.yaml, transfer_mountaincar_tops.yaml). One trial = one seed, 3-5 min
  of one core.
  rein2 study run benchmarks/studies/transfer_three_tier.yaml --results benchmarks/results --workers 2
results: transfer_three_tier
run: three-tier-families
args:
  middles:
    - {config: configs/transfer/factory_conditioned_equivariant.yaml,
       tops: "{results}/../transfer_cartpole_equivariant/equivariant",
       adapt: {candidates: 200, sigma_mult: 1.0, screen_episodes: 2, fallback: true}}
    - {config: configs/transfer/acrobot_conditioned_equivariant.yaml,
       tops: "{results}/../transfer_acrobot_equivariant/equivariant",
       adapt: {candidates: 200, sigma_mult: 0.5, screen_episodes: 2, fallback: true, cut: true}}
    - {config: configs/transfer/mountaincar_conditioned_probe.yaml,
       tops: "{results}/../transfer_mountaincar/probe",
       adapt: {candidates: 200, sigma_mult: 0.5, screen_episodes: 2, fallback: true, cut: true}}
  seed: "{seed}"
  top_steps: "{steps}"
  scale: "{scale}"
  log_std: "{log_std}"
  variant: "{variant}"
  out: "{results}"
variants:
  loud_256: {steps: 256, scale: 1.0, log_std: 0.0}
axes:
  seed: [700, 701, 702, 703, 704, 705]
outputs: ["{variant}/seed{seed}.json"]
fields: {MountainCar two: within.two_tier.MountainCarFamily-v0, MountainCar three: within.three_tier.MountainCarFamily-v0, top's inner steps: top_inner_steps}
report: {run: three-tier-report, args: {root: "{results}", variants: [tune/scale0.5_256, tune/scale1_256,
                                                        tune/loud_256, loud_256]}}
