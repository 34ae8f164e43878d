name: linear_explore_perenv
record: ../results/linear_explore_perenv   # the committed trials.csv and report.md (docs/guide/studies.md)
description: per-env outer settings for the linear formulation, seeds 0-2
trials:
  - config: configs/mountaincar_ppo_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.learner.learning_rate_times_k: 0.134, nodes.meta.learner.kwargs: {n_steps: 4, batch_size: 4, n_epochs: 20, clip_range: 0.3, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253}}, nodes.meta.outer.action_mode: absolute, nodes.meta.outer.scale_by_obs_bounds: true}
    variants:
      t34_s05: {nodes.meta.outer.action_scale: 0.5}
      t34_s1: {nodes.meta.outer.action_scale: 1.0}
      t34_s025: {nodes.meta.outer.action_scale: 0.25}
  - config: configs/mountaincar_a2c_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.5}}, nodes.meta.outer.action_mode: absolute, nodes.meta.outer.scale_by_obs_bounds: true}
    variants:
      a_s05: {nodes.meta.outer.action_scale: 0.5}
      a_s1: {nodes.meta.outer.action_scale: 1.0}
  - config: configs/acrobot_ppo_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 700
    snapshots: [250, 700]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.learner.learning_rate_times_k: 0.134, nodes.meta.learner.kwargs: {n_steps: 4, batch_size: 4, n_epochs: 20, clip_range: 0.3, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253}}}
    variants:
      t34_abs05_bounds: {nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 0.5, nodes.meta.outer.scale_by_obs_bounds: true}
      t34_off2: {nodes.meta.outer.action_mode: offset, nodes.meta.outer.action_scale: 2.0}
      t34_abs2: {nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 2.0}
  - config: configs/acrobot_a2c_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 700
    snapshots: [250, 700]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.5}}}
    variants:
      a_off2: {nodes.meta.outer.action_mode: offset, nodes.meta.outer.action_scale: 2.0}
      a_abs2: {nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 2.0}
