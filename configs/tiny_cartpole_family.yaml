# tiny_two_tier.yaml on a CartPole physics variant (CartPoleFamily-v0, "long": a 1.5 m pole):
# seconds, for tests and smoke checks. Other variants: rein2_tiers.inner.family.cartpole_variants().
name: tiny_cartpole_family
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner: {algo: ppo, net_arch: [16], kwargs: {n_steps: 8, batch_size: 8, n_epochs: 1}}
      outer: {horizon: 4}
    - id: inner
      learner: {algo: dqn, net_arch: [16]}
      env: {id: CartPoleFamily-v0, kwargs: {length: 0.75}}
  edges:
    - {parent: meta, child: inner, strategy: {name: random, fraction: 0.05}}
evaluation: {backend: vector, episodes: 3, recheck_episodes: 3, final_episodes: 5}
train: {meta_steps: 8, checkpoint_every: 8, log_formats: [csv]}
