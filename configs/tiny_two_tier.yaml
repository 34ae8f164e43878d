# A tiny two-tier run for tests and smoke checks: seconds, not minutes.
name: tiny_two_tier
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner: {algo: ppo, net_arch: [16], kwargs: {n_steps: 8, batch_size: 8, n_epochs: 1}}
      outer: {horizon: 4}
    - id: inner
      learner: {algo: dqn, net_arch: [16]}
      env: CartPole-v1
  edges:
    - {parent: meta, child: inner, strategy: {name: random, fraction: 0.05}}
evaluation: {backend: vector, episodes: 3, recheck_episodes: 3, final_episodes: 5}
train: {meta_steps: 16, checkpoint_every: 8, log_formats: [csv]}
