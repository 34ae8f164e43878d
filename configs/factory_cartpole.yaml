# A three-tier factory over a family of CartPole tasks, built to learn at every tier
# (docs/record/factory.md). top writes one shared vector into every middle node: the output bias of
# its acting network, i.e. a common offset of the generated DQN weights; each middle node is
# the best two-tier meta-learner (configs/cartpole_ppo_dqn_best.yaml) and learns from its own
# leaf at every factory step (train.schedule: simultaneous); the top acts once per middle rollout.
#
#   top (PPO) ─shared─> mid_a (PPO) ──> leaf_a (DQN, CartPole, pole length 0.75)
#                  ├──> mid_b (PPO) ──> leaf_b (DQN, CartPole, force 14)
#                  └──> mid_c (PPO) ──> leaf_c (DQN, CartPole, gravity 14)
#
# seed_name makes the members of the family interchangeable: every middle node starts from the
# same network, every leaf from the same Q-net with the same RBV subset, so the top's vector
# means the same thing to each of them, and to a middle node that joins later.
name: factory_cartpole
seed: 0
hierarchy:
  nodes:
    - id: top
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.095
        # A quiet top: its exploration noise moves every middle node's policy, and a middle's
        # PPO update is only sound for the policy that collected its rollout. With the
        # two-tier std (log_std -0.95) and scale 1 the leaves learned 3x slower (docs/record/factory.md).
        kwargs: {n_steps: 8, batch_size: 8, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: -2.5}}
      outer:
        horizon: 16
        action_mode: offset
        action_scale: 0.5
        observation: zeros
        shared_action: true
        # One top action per middle rollout (the middles' n_steps: 8), rewarded by how much the
        # middles' reward rose over it: a parent is good when its children learn, not when its
        # first guess is good.
        act_every: 8
        hold_score: improvement
    - &mid
      id: mid_a
      seed_name: mid
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.095
        kwargs: {n_steps: 8, batch_size: 8, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: -0.95}}
      outer: {horizon: 16, action_mode: offset, action_scale: 2.0, observation: zeros, normalize: true}
    - {<<: *mid, id: mid_b}
    - {<<: *mid, id: mid_c}
    # Three members of the CartPole family (rein2_tiers.inner.family.cartpole_variants());
    # short, weak and heavy are held out for the transfer experiment (docs/record/factory.md).
    - {id: leaf_a, seed_name: leaf, learner: {algo: dqn}, env: {id: CartPoleFamily-v0, kwargs: {length: 0.75}}}
    - {id: leaf_b, seed_name: leaf, learner: {algo: dqn}, env: {id: CartPoleFamily-v0, kwargs: {force_mag: 14.0}}}
    - {id: leaf_c, seed_name: leaf, learner: {algo: dqn}, env: {id: CartPoleFamily-v0, kwargs: {gravity: 14.0}}}
  edges:
    # The middle actor's last tensor is its output bias (46 entries, one per generated weight).
    - {parent: top, child: mid_a, strategy: {name: output_first, size: 46}}
    - {parent: top, child: mid_b, strategy: {name: output_first, size: 46}}
    - {parent: top, child: mid_c, strategy: {name: output_first, size: 46}}
    - {parent: mid_a, child: leaf_a, strategy: {name: random, fraction: 0.01}}
    - {parent: mid_b, child: leaf_b, strategy: {name: random, fraction: 0.01}}
    - {parent: mid_c, child: leaf_c, strategy: {name: random, fraction: 0.01}}
evaluation: {backend: vector, episodes: 10, recheck_episodes: 20, final_episodes: 100}
train:
  meta_steps: 1000
  schedule: simultaneous
  checkpoint_every: 250
  log_formats: [csv]
