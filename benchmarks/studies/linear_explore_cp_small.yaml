name: linear_explore_cp_small
record: ../results/linear_explore_cp_small   # the committed trials.csv and report.md (docs/guide/studies.md)
description: small fully-written inner nets, CartPole, tuning seeds
trials:
  - config: configs/cartpole_ppo_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 300
    snapshots: [75, 300]
    window: 50
    variants:
      base: {}
      linear_full: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}}
      h8_full: {nodes.inner.learner.net_arch: [8], edges.inner.strategy: {name: full}}
      h16_full: {nodes.inner.learner.net_arch: [16], edges.inner.strategy: {name: full}}
