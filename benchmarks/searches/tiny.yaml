# A search to try `rein2 study tune` on: 6 points of the tiny two-tier config, seconds each (docs/guide/tuning.md).
#   rein2 study tune benchmarks/searches/tiny.yaml --workers 2 --results /tmp/rein2_results
name: tune_tiny
trials:
  - config: configs/tiny_two_tier.yaml
    seeds: [0, 1]
    meta_steps: 16
    window: 4
    window_kind: trailing
search:
  n_trials: 6
  space:
    nodes.meta.learner.kwargs.learning_rate: {float: [1.0e-4, 1.0e-2], log: true}
    nodes.meta.outer.action_scale: {float: [0.5, 2.0]}
    nodes.meta.learner.kwargs.n_epochs: {int: [1, 3]}
    nodes.meta.outer.observation: {categorical: [difference, zeros]}
  sampler: {seed: 0, n_startup_trials: 2}
  pruner: {n_startup_trials: 1, every: 4}
