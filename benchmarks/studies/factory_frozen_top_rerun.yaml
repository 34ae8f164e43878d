# The frozen-top control of the factory study (docs/record/factory.md) rerun on twelve more seeds, 20-31, never
# used before: the three-tier factory (configs/factory_cartpole.yaml: learning top, the middles learning)
# against the same factory with its top frozen at its initial weights. Does the learning top pay?
#   rein2 study run benchmarks/studies/factory_frozen_top_rerun.yaml --workers 2
name: factory_frozen_top_rerun
record: ../results/factory_frozen_top_rerun
factory_report: true
description: The factory's learning top against its frozen top, the middles learning; fresh seeds 20-31, 1 000 meta-steps.
trials:
  - config: configs/factory_cartpole.yaml
    label: factory
    seeds: [20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 100
    paper: null
    variants:
      learning_top: {}
      frozen_top: {train.frozen: [top]}
