# A top conditioned on the task, privileged: it reads the task's descriptor (docs/guide/generate.md,
# "What a conditioned top is").
# The two-tier template: the top (PPO, the settings of cartpole_ppo_dqn_linear_wide_best.yaml)
# writes every weight of a linear Q-net (net_arch [], strategy full, action_mode absolute), so its
# action names one agent on every seed. context descriptor: the top's observation of a child is its
# env kwargs as 10 numbers (force_sign, obs_signs, log physics ratios; inner.family.task_descriptor),
# as hypernetwork zero-shot work does; nothing is charged for it. One outer env per training member;
# the top's one policy maps each child's descriptor to that child's weights, its reward is that
# child's normalised score. PPO's minibatch is the whole rollout (n_steps x tasks; batch_size 4 =
# n_steps is what it is with one task: the two-tier setting).
# A conditioned top is an ordinary run config: its meta-learner's context names what it sees of each
# task and its training members; `rein2 train` trains it (one outer env per member). batch_size
# 44 = n_steps x members: PPO's minibatch is the whole rollout, every task's step in each update.
name: factory_conditioned_descriptor
seed: 0
hierarchy:
  nodes:
    - id: meta
      context:
        mode: descriptor
        # The hard family's training members (rein2_tiers.inner.family.hard_training_members): one sign change
        # at a time, physics in range. Held-out members (hard_heldout_members) are never trained on.
        members: [default, long, weak, reversed, reversed-short, flip-angle, flip-angle-strong, flip-spin,
                  flip-spin-heavy, flip-cart, flip-speed-high-gravity]
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.134
        kwargs: {n_steps: 4, batch_size: 44, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253}, target_kl: 0.05}
      outer:
        horizon: 16
        action_mode: absolute
        action_scale: 0.5
        action_bound: 2.0
        scale_by_obs_bounds: true
        observation: zeros
        normalize: true
    - id: inner
      learner: {algo: dqn, net_arch: []}
      env: {id: CartPoleFamily-v0}
  edges:
    - {parent: meta, child: inner, strategy: {name: full}}
evaluation: {backend: vector, episodes: 10}
train: {meta_steps: 2772}  # 2,750 rounded up to whole rollouts of 44 (n_steps x 11 members), as SB3's learn() ran them
