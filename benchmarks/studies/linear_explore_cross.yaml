name: linear_explore_cross
record: ../results/linear_explore_cross   # the committed trials.csv and report.md (docs/guide/studies.md)
description: the CartPole-tuned linear candidates on Acrobot and MountainCar, seeds 0-2
trials:
  - config: configs/acrobot_ppo_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 700
    snapshots: [250, 700]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.outer.scale_by_obs_bounds: true,
                nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 0.5}
    variants:
      t23: {nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 8, batch_size: 8, n_epochs: 10, clip_range: 0.3, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.186}}}
      t5: {nodes.meta.learner.learning_rate_times_k: 0.263, nodes.meta.learner.kwargs: {n_steps: 16, batch_size: 16, n_epochs: 1, clip_range: 0.3, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.488}}}
  - config: configs/acrobot_a2c_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 700
    snapshots: [250, 700]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.outer.scale_by_obs_bounds: true,
                nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 0.5}
    variants:
      a_std02: {nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.186}}}
  - config: configs/mountaincar_ppo_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.outer.scale_by_obs_bounds: true,
                nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 0.5}
    variants:
      t23: {nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 8, batch_size: 8, n_epochs: 10, clip_range: 0.3, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.186}}}
      t5: {nodes.meta.learner.learning_rate_times_k: 0.263, nodes.meta.learner.kwargs: {n_steps: 16, batch_size: 16, n_epochs: 1, clip_range: 0.3, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.488}}}
  - config: configs/mountaincar_a2c_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.outer.scale_by_obs_bounds: true,
                nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 0.5}
    variants:
      a_std02: {nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.186}}}
  - config: configs/cartpole_a2c_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 1000
    snapshots: [75, 1000]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}, nodes.meta.outer.scale_by_obs_bounds: true,
                nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 0.5}
    variants:
      a_std02: {nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.186}}}
      a_std02_lr3x: {nodes.meta.learner.learning_rate_times_k: 0.12, nodes.meta.learner.kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.186}}}
      a_stdm05: {nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.5}}}
      a_n16: {nodes.meta.learner.learning_rate_times_k: 0.04, nodes.meta.learner.kwargs: {n_steps: 16, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.186}}}
