name: linear_explore_cp_lin
record: ../results/linear_explore_cp_lin   # the committed trials.csv and report.md (docs/guide/studies.md)
description: linear fully-written inner net, CartPole, tuning seeds; knobs
trials:
  - config: configs/cartpole_ppo_dqn_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 300
    snapshots: [75, 300]
    window: 50
    overrides: {nodes.inner.learner.net_arch: [], edges.inner.strategy: {name: full}}
    variants:
      lr2x: {nodes.meta.learner.learning_rate_times_k: 0.19}
      lr4x: {nodes.meta.learner.learning_rate_times_k: 0.38}
      nsteps4: {nodes.meta.learner.kwargs.n_steps: 4, nodes.meta.learner.kwargs.batch_size: 4}
      std0: {nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 0.0}
      scale4: {nodes.meta.outer.action_scale: 4.0}
      scale1: {nodes.meta.outer.action_scale: 1.0}
      absolute4: {nodes.meta.outer.action_mode: absolute, nodes.meta.outer.action_scale: 4.0}
      unnorm: {nodes.meta.outer.normalize: false}
