name: linear_explore_other_lin
record: ../results/linear_explore_other_lin   # the committed trials.csv and report.md (docs/guide/studies.md)
description: linear fully-written inner net, Acrobot and MountainCar, tuning seeds
trials:
  - config: configs/acrobot_ppo_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 700
    snapshots: [700]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}}
    variants:
      lin: {}
      lin_std0: {nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 0.0}
  - config: configs/mountaincar_ppo_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}}
    variants:
      lin: {}
      lin_abs20: {nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 20.0}
      lin_std0: {nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 0.0}
