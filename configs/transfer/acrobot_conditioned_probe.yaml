# A top conditioned on the task, no descriptor, on the Acrobot family
# (docs/record/families.md, "The Acrobot family").
# The two-tier template of configs/acrobot_ppo_dqn_linear_best.yaml (its PPO meta-learner: trial 34's
# settings, target_kl 0.05) made seed-independent as the CartPole conditioned tops are: the top writes every
# weight of a linear Q-net (net_arch [], strategy full: 6 x 3 + 3 = 21 weights) in action_mode absolute, so
# its action names one agent on every seed (the template's offset mode would be an offset to each seed's own
# initial net). action_scale 0.5 / action_bound 2 as the CartPole conditioned configs (for a linear argmax
# agent whose every weight is written the scale is moot); no scale_by_obs_bounds (on Acrobot it shrinks the
# angular-velocity weights: docs/record/table1.md). The top itself is linear (net_arch []): on the sign
# transforms the probe's feature i is effective_sign_i times a magnitude, and the ideal weights are
# W * effective_signs, linear in the features.
# context probe: one open-loop probe episode on the child's env (torque +1 for 5 steps, then -1 for 5: 10
# inner steps, charged); the 12 features are the two phases' observation changes over AcrobotFamily-v0's
# default member's (rein2_tiers.inner.families.ACROBOT_PROBE_SCALE).
# A conditioned top is an ordinary run config: its meta-learner's context names what it sees of each
# task and its training members; `rein2 train` trains it (one outer env per member). batch_size
# 48 = n_steps x members: PPO's minibatch is the whole rollout, every task's step in each update.
name: acrobot_conditioned_probe
seed: 0
hierarchy:
  nodes:
    - id: meta
      context:
        mode: probe
        probe_steps: 5
        # The Acrobot family's training members (rein2_tiers.inner.acrobot_family.acrobot_training_members): one
        # change of sign at a time, physics in range. Held-out members (acrobot_heldout_members) are never trained on.
        members: [acro-default, acro-heavy-tip, acro-light-base, acro-long-base, acro-reversed,
                  acro-reversed-stiff, acro-flip-spin2, acro-flip-spin2-short, acro-flip-spin1,
                  acro-flip-sin1, acro-flip-sin2-loose, acro-flip-cos1-far-tip]
      learner:
        algo: ppo
        net_arch: []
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
