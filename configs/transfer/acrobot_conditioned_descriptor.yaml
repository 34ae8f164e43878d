# A top conditioned on the task, privileged, on the Acrobot family (docs/record/transfer.md): it reads the
# task's descriptor (rein2_tiers.inner.acrobot_family.acrobot_descriptor: torque_sign, the six obs_signs and
# the log ratios of the six link constants to Acrobot-v1's; 13 numbers), as hypernetwork zero-shot work does;
# nothing is charged for it. Everything else is configs/transfer/acrobot_conditioned_probe.yaml, except the
# top's net: [64, 64], the CartPole descriptor top's (configs/transfer/factory_conditioned_descriptor.yaml,
# tuned on CartPole seeds 0-2). Not tuned on Acrobot: the held-out seeds 10-15 ran with this file as it is.
# A conditioned top is an ordinary run config: its meta-learner's context names what it sees of each
# task and its training members; `rein2 train` trains it (one outer env per member). batch_size
# 48 = n_steps x members: PPO's minibatch is the whole rollout, every task's step in each update.
name: acrobot_conditioned_descriptor
seed: 0
hierarchy:
  nodes:
    - id: meta
      context:
        mode: descriptor
        # The Acrobot family's training members (rein2_tiers.inner.acrobot_family.acrobot_training_members): one
        # change of sign at a time, physics in range. Held-out members (acrobot_heldout_members) are never trained on.
        members: [acro-default, acro-heavy-tip, acro-light-base, acro-long-base, acro-reversed,
                  acro-reversed-stiff, acro-flip-spin2, acro-flip-spin2-short, acro-flip-spin1,
                  acro-flip-sin1, acro-flip-sin2-loose, acro-flip-cos1-far-tip]
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.134
        kwargs: {n_steps: 4, batch_size: 48, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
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
      env: {id: AcrobotFamily-v0}
  edges:
    - {parent: meta, child: inner, strategy: {name: full}}
evaluation: {backend: vector, episodes: 10}
train: {meta_steps: 3024}  # 3,000 rounded up to whole rollouts of 48 (n_steps x 12 members), as SB3's learn() ran them
