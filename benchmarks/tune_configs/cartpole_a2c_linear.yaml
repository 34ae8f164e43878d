# The base of the A2C linear-formulation Optuna study (its search file samples the meta-learner and outer knobs):
# the PPO study's base (cartpole_ppo_linear.yaml) with an A2C meta-learner. Tuning seeds 0-2.
#   rein2 study tune benchmarks/searches/cartpole_a2c_linear.yaml --workers 2   (docs/guide/tuning.md)
name: cartpole_a2c_dqn_linear_tune
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: a2c
        net_arch: [64, 64]
        kwargs: {n_steps: 8, learning_rate: 0.003, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.5}}
      outer: {horizon: 16, action_mode: offset, action_scale: 1.0, normalize: true}
    - id: inner
      learner: {algo: dqn, net_arch: []}
      env: CartPole-v1
  edges:
    - parent: meta
      child: inner
      strategy: {name: full}
evaluation: {backend: vector, episodes: 10, recheck_episodes: 20, final_episodes: 100}
train: {meta_steps: 1000, checkpoint_every: 250, out_dir: runs}
