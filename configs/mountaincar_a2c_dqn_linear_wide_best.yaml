# REIN-2 on MountainCar with an A2C meta-learner and a wide action Box (docs/record/table1.md,
# "What we tried"): mountaincar_a2c_dqn_linear_best.yaml with two changes, measured on the
# tuning seeds 0-2 (benchmarks/studies/mc_bound_explore.yaml):
#   outer.action_bound 100     the action Box is +-100, not +-1: no clip corner where every sample becomes one
#                              agent ("push with the velocity", -129.9); generated agents -114.2 +- 0.7 at 5 000
#                              meta-steps (clipped: -130.7), prepared agents -107.4, -107.1, -105.6
#   recheck_episodes 100       the best-agent tracker re-checks on 100 episodes, as in the PPO wide config (on
#                              the held-out seeds, 20-episode re-checks kept lucky agents: -111.4, -112.2)
# It is the study variant bound100_recheck100 of benchmarks/studies/table1_mountaincar_full.yaml
# (tests/test_study.py checks that the two are the same config).
name: mountaincar_a2c_dqn_linear_wide_best
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: a2c
        net_arch: [64, 64]
        learning_rate_times_k: 0.04   # SB3 gets lr = this / k
        kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.5}}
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
  checkpoint_every: 5000
  out_dir: runs
