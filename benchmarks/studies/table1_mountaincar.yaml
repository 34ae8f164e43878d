# Table 1, MountainCar-v0, first snapshot (meta-step 250) on seeds never used for tuning; paper-faithful vs best.
# Raise meta_steps/snapshots to the paper's later snapshots to continue the finished runs from their checkpoints.
#   rein2 study run benchmarks/studies/table1_mountaincar.yaml --workers 2
name: table1_mountaincar
record: ../results/table1_mountaincar   # the committed trials.csv and report.md (docs/guide/studies.md)
description: MountainCar-v0 REIN-2, paper-faithful vs best, held-out seeds 10, 11, 12.
trials:
  - config: configs/mountaincar_ppo_dqn.yaml
    seeds: [10, 11, 12]
    meta_steps: 250
    snapshots: [250]
    window: 50
  - config: configs/mountaincar_ppo_dqn_best.yaml
    seeds: [10, 11, 12]
    meta_steps: 250
    snapshots: [250]
    window: 50
    variants:
      base: {}
      unnormalized: {nodes.meta.outer.normalize: false}   # our first best (before reward normalisation)
  - config: configs/mountaincar_a2c_dqn.yaml
    seeds: [10, 11, 12]
    meta_steps: 250
    snapshots: [250]
    window: 50
  - config: configs/mountaincar_a2c_dqn_best.yaml
    seeds: [10, 11, 12]
    meta_steps: 250
    snapshots: [250]
    window: 50
    variants:
      base: {}
      unnormalized: {nodes.meta.outer.normalize: false}   # our first best (before reward normalisation)
