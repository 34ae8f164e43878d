# The base of the linear-formulation Optuna study (its search file samples the meta-learner and outer knobs):
# the paper-faithful cartpole_ppo_dqn.yaml with a linear DQN Q-net whose 10 weights are all written,
# and rewards normalised (measured helpful on the RBV formulation).
#   rein2 study tune benchmarks/searches/cartpole_ppo_linear.yaml --workers 2   (docs/guide/tuning.md)
name: cartpole_ppo_dqn_linear_tune
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: ppo
        net_arch: [64, 64]
        kwargs: {n_steps: 16, batch_size: 16, n_epochs: 10, learning_rate: 0.003, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: -0.5}}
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
