name: linear_explore_mc_lin
record: ../results/linear_explore_mc_lin   # the committed trials.csv and report.md (docs/guide/studies.md)
description: MountainCar linear full, inputs scaled by obs bounds
trials:
  - config: configs/mountaincar_ppo_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 500
    snapshots: [250, 500]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.outer.scale_by_obs_bounds: true}
    variants:
      lin_obs: {}
      lin_obs_std0: {nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 0.0}
      lin_obs_abs: {nodes.meta.outer.action_mode: absolute}
      h64_obs: {nodes.inner.learner.net_arch: [64, 64], edges.inner.strategy: {name: random, fraction: 0.01}}
