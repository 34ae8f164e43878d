# A top conditioned on the task through the probe only, on the MountainCar family (docs/record/families.md,
# "The MountainCar family"): the MountainCar descriptor config with the probe context (5 pushes right, then 5
# left: 10 inner steps, charged; 4 features), a linear top (as the CartPole and Acrobot probe tops), and the
# single-task MountainCar lesson of a wide action Box with inputs scaled by their bounds (action_bound 100,
# scale_by_obs_bounds; docs/record/table1.md). Seeds 0-2 (benchmarks/studies/transfer_mountaincar_tops.yaml):
# 5/7 held-out members solved zero-shot on each seed at 3 000 meta-steps, the same at 12 000.
# No probe_equivariant here: flipping both observations moves the car as reversing the action does (the
# position flip is a mirror about -0.5), so signs read from the probe's directions cannot tell those apart,
# though the two tasks need different agents (docs/record/families.md, "The MountainCar family").
name: mountaincar_conditioned_probe
seed: 0
hierarchy:
  nodes:
    - id: meta
      context:
        mode: probe
        probe_steps: 5
        # The MountainCar family's training members (rein2_tiers.inner.mountaincar_family.mountaincar_training_members):
        # one change at a time. Held-out members (mountaincar_heldout_members) are never trained on.
        members: [mc-default, mc-weak, mc-slightly-strong, mc-strong, mc-light, mc-slightly-light,
                  mc-slightly-heavy, mc-heavy, mc-reversed, mc-flip-position, mc-flip-velocity]
      learner:
        algo: ppo
        net_arch: []
        learning_rate_times_k: 0.134
        kwargs: {n_steps: 4, batch_size: 44, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253}, target_kl: 0.05}
      outer:
        horizon: 16
        action_mode: absolute
        action_scale: 0.5
        action_bound: 100.0
        scale_by_obs_bounds: true
        observation: zeros
        normalize: true
    - id: inner
      learner: {algo: dqn, net_arch: []}
      env: {id: MountainCarFamily-v0}
  edges:
    - {parent: meta, child: inner, strategy: {name: full}}
evaluation: {backend: vector, episodes: 10}
train: {meta_steps: 3036}  # 3,000 rounded up to whole rollouts of 44 (n_steps x 11 members)
