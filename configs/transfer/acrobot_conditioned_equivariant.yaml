# The Acrobot probe top made equivariant to the family's sign flips (docs/record/families.md, "The Acrobot
# family"): configs/transfer/acrobot_conditioned_probe.yaml with one change, context.mode probe_equivariant.
# The same probe episode (torque +1 for 5 steps, then -1 for 5: 10 inner steps, charged) is read twice: the
# family's sign reader (rein2_tiers.inner.acrobot_family.acrobot_probe_signs) names the task's effective sign
# per observation dimension from relations the physics cannot change (the cosines start near +1, joint 2 turns
# with the torque, a velocity is the rate of its angle), and every write multiplies the leaf's input weights
# by it; the top observes only the 12 features' magnitudes, the physics. A sign pattern no training member
# has (every held-out member's) is then the agent of its unflipped physics seen through the flips.
# Every other setting is the probe top's, fixed before any run (nothing tuned for this mode).
name: acrobot_conditioned_equivariant
seed: 0
hierarchy:
  nodes:
    - id: meta
      context:
        mode: probe_equivariant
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
