# A top conditioned on the task, privileged, on the MountainCar family (docs/record/transfer.md): it reads
# the task's descriptor (rein2_tiers.inner.mountaincar_family.mountaincar_descriptor: action_sign, the two
# obs_signs and the log ratios of force and gravity to MountainCar-v0's; 5 numbers), as hypernetwork
# zero-shot work does; nothing is charged for it. The settings are the Acrobot descriptor top's
# (configs/transfer/acrobot_conditioned_descriptor.yaml) with the MountainCar members; not tuned or run
# on MountainCar. batch_size 44 = n_steps x members: PPO's minibatch is the whole rollout.
name: mountaincar_conditioned_descriptor
seed: 0
hierarchy:
  nodes:
    - id: meta
      context:
        mode: descriptor
        # The MountainCar family's training members (rein2_tiers.inner.mountaincar_family.mountaincar_training_members):
        # one change at a time. Held-out members (mountaincar_heldout_members) are never trained on.
        members: [mc-default, mc-weak, mc-slightly-strong, mc-strong, mc-light, mc-slightly-light,
                  mc-slightly-heavy, mc-heavy, mc-reversed, mc-flip-position, mc-flip-velocity]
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
        scale_by_obs_bounds: false
        observation: zeros
        normalize: true
    - id: inner
      learner: {algo: dqn, net_arch: []}
      env: {id: MountainCarFamily-v0}
  edges:
    - {parent: meta, child: inner, strategy: {name: full}}
evaluation: {backend: vector, episodes: 10}
train: {meta_steps: 3036}  # 3,000 rounded up to whole rollouts of 44 (n_steps x 11 members)
