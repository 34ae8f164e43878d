# Carrying a factory to a task it never saw (docs/record/factory.md): a new middle node on a
# held-out member of the CartPole family, under a top that a factory run trained
# (configs/factory_cartpole.yaml). The top is frozen: it writes its learned vector (the output bias
# of the middle's acting network) into the new middle node, which learns from there as any
# two-tier meta-learner does. seed_name mid / leaf make the new nodes start exactly as the
# factory's members did, so the top's vector means the same to them.
#
#   rein2 study run benchmarks/studies/factory_cartpole_transfer.yaml
#
# learner.init_from (below, set per seed by the study) names the trained top's zip; without it
# the top is at its initial weights: the "untrained" control.
name: factory_cartpole_transfer
seed: 0
hierarchy:
  nodes:
    - id: top
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.095
        kwargs: {n_steps: 8, batch_size: 8, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: -2.5}}
      outer: {horizon: 16, action_mode: offset, action_scale: 0.5, observation: zeros,
              shared_action: true, act_every: 8, hold_score: improvement}
    - id: mid_new
      seed_name: mid
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.095
        kwargs: {n_steps: 8, batch_size: 8, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: -0.95}}
      outer: {horizon: 16, action_mode: offset, action_scale: 2.0, observation: zeros, normalize: true}
    - {id: leaf_new, seed_name: leaf, learner: {algo: dqn}, env: {id: CartPoleFamily-v0, kwargs: {length: 0.3}}}
  edges:
    - {parent: top, child: mid_new, strategy: {name: output_first, size: 46}}
    - {parent: mid_new, child: leaf_new, strategy: {name: random, fraction: 0.01}}
evaluation: {backend: vector, episodes: 10, recheck_episodes: 20, final_episodes: 100}
train:
  meta_steps: 600
  schedule: simultaneous
  frozen: [top]
  checkpoint_every: 250
  log_formats: [csv]
