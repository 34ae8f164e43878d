# The linear-formulation Optuna search of the PPO meta-learner (docs/guide/tuning.md), on the tuning seeds 0-2:
# the search space of benchmarks/results/tune/cartpole_ppo_linear (made by the Optuna script rein2 study tune replaced, with
# --obs-bounds, commit b6012e5), its objective (the mean generated score over every meta-step of every seed)
# and its pruner (after each seed, against the median of earlier points).
#   rein2 study tune benchmarks/searches/cartpole_ppo_linear.yaml --workers 2
name: tune_cartpole_ppo_linear
description: PPO meta-learner x linear DQN on CartPole; meta-learner and outer settings; seeds 0-2.
trials:
  - config: benchmarks/tune_configs/cartpole_ppo_linear.yaml
    seeds: [0, 1, 2]
    meta_steps: 1000
    snapshots: [1000]
    window: 1000                      # (0, 1000]: every meta-step, the area under the learning curve
    window_kind: trailing
    overrides: {train.checkpoint_every: 250}
search:
  n_trials: 36
  space:
    nodes.meta.outer.observation: {categorical: [difference, zeros, state]}
    nodes.meta.learner.kwargs.learning_rate: {float: [1.0e-4, 3.0e-2], log: true}
    nodes.meta.learner.kwargs.policy_kwargs.log_std_init: {float: [-2.0, 0.5]}
    nodes.meta.outer.action_scale: {categorical: [0.5, 1.0, 2.0]}
    nodes.meta.outer.action_mode: {categorical: [offset, absolute]}
    nodes.meta.learner.kwargs.n_steps:
      {categorical: [4, 8, 16, 32], also: [nodes.meta.learner.kwargs.batch_size]}
    nodes.meta.learner.kwargs.n_epochs: {categorical: [1, 5, 10, 20]}
    nodes.meta.learner.kwargs.clip_range: {categorical: [0.1, 0.2, 0.3]}
    nodes.meta.outer.scale_by_obs_bounds: {categorical: [false, true]}
  objective: {metric: score, snapshot: 1000, direction: maximize}
  sampler: {name: tpe, seed: 0, n_startup_trials: 8}
  pruner: {name: median, n_startup_trials: 8, n_warmup_steps: 0, every: 1000}
