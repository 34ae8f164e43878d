# A tiny three-tier factory for tests and smoke checks: seconds, not minutes.
# top (PPO) writes three middle meta-learners; each middle node writes one DQN leaf.
# mid_ppo and mid_a2c are agents of the factory (trainable: true, the default) and train
# with their own algorithm; mid_frozen is trainable: false, so it acts with the weights its
# parent generates and learns nothing itself.
name: tiny_three_tier
seed: 0
hierarchy:
  nodes:
    - id: top
      learner: {algo: ppo, net_arch: [16], kwargs: {n_steps: 4, batch_size: 4, n_epochs: 1}}
      outer: {horizon: 4}
    - id: mid_ppo
      learner: {algo: ppo, net_arch: [16], kwargs: {n_steps: 4, batch_size: 4, n_epochs: 1}}
      outer: {horizon: 4, normalize: true}
    - id: mid_a2c
      learner: {algo: a2c, net_arch: [16], kwargs: {n_steps: 4}}
      outer: {horizon: 4, normalize: true}
    - id: mid_frozen
      learner: {algo: ppo, net_arch: [16], kwargs: {n_steps: 4, batch_size: 4, n_epochs: 1}}
      trainable: false
      outer: {horizon: 4, normalize: true}
    - id: cart_a
      learner: {algo: dqn, net_arch: [16]}
      env: CartPole-v1
    - id: cart_b
      learner: {algo: dqn, net_arch: [16]}
      env: CartPole-v1
    - id: cart_c
      learner: {algo: dqn, net_arch: [16]}
      env: CartPole-v1
  edges:
    - {parent: top, child: mid_ppo, strategy: {name: random, size: 4}}
    - {parent: top, child: mid_a2c, strategy: {name: random, size: 4}}
    - {parent: top, child: mid_frozen, strategy: {name: random, size: 4}}
    - {parent: mid_ppo, child: cart_a, strategy: {name: random, fraction: 0.05}}
    - {parent: mid_a2c, child: cart_b, strategy: {name: random, fraction: 0.05}}
    - {parent: mid_frozen, child: cart_c, strategy: {name: random, fraction: 0.05}}
evaluation: {backend: serial, episodes: 2, recheck_episodes: 2, final_episodes: 3}
train: {meta_steps: 12, block_steps: 4, checkpoint_every: 12, log_formats: [csv], progress_bar: false}
