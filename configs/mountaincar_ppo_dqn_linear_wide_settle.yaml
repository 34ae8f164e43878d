# REIN-2 on MountainCar for the paper's later Table 1 snapshots (docs/record/table1.md, "MountainCar to the
# end of the budget"): mountaincar_ppo_dqn_linear_wide_best.yaml with two changes, measured on the tuning
# seeds 0-2 (benchmarks/studies/mc_settle_tune.yaml):
#   learning_rate_decay_to 0   the learning rate falls linearly to 0 by the last meta-step: on fresh seeds the
#                              wide config's generated agents drifted back after 70 000 meta-steps (two seeds
#                              fell to -200, one right after a single large-KL update); seeds 0-2: -108.9 at 70 000,
#                              -107.4 at 150 000
#   train.n_envs 8, n_steps 1  8 agents scored per SB3 step, in one backend call: the same update (8 samples of
#                              one policy, the same epochs and minibatch) as n_steps 8 on one env, 2.7x faster
# It is the study variant pop_decay0 of benchmarks/studies/mc_settle_tune.yaml
# (tests/test_study.py checks that the two are the same config).
name: mountaincar_ppo_dqn_linear_wide_settle
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.04   # SB3 gets lr = this / k
        learning_rate_decay_to: 0.0   # ... falling linearly to 0 by the last meta-step
        kwargs: {n_steps: 1, batch_size: 8, n_epochs: 10, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: 1.2},
                 target_kl: 0.05}   # stops PPO's epochs once an update has moved too far
      outer:
        horizon: 16
        action_mode: absolute
        action_scale: 0.5
        action_bound: 100.0   # a wide action Box: no clip corner for the policy's mean to run into
        scale_by_obs_bounds: true
        observation: zeros
        normalize: true
    - id: inner
      learner: {algo: dqn, net_arch: []}   # a linear Q-network
      env: MountainCar-v0
  edges:
    - parent: meta
      child: inner
      strategy: {name: full}
evaluation:
  backend: vector
  episodes: 10
  recheck_episodes: 100
  final_episodes: 100
train:
  meta_steps: 150000
  n_envs: 8             # with n_steps 1: rollouts of 8 agents, scored in one backend call
  checkpoint_every: 5000
  out_dir: runs
