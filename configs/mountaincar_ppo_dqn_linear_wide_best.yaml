# REIN-2, our best MountainCar formulation for prepared agents (docs/record/table1.md, "What we tried"):
# mountaincar_ppo_dqn_linear_best.yaml with three changes, each measured on the
# tuning seeds 0-2 (benchmarks/studies/mc_bound_explore.yaml, mc_bound_early.yaml, mc_bound_std.yaml):
#   outer.action_bound 100     the action Box is +-100, not +-1. SB3 clips samples to the Box, and with +-1 the
#                              meta-policy's means ran past it: every sample became "push with the velocity"
#                              (-129.9) and the gradient vanished. A linear argmax agent depends only on the
#                              direction of its weights, so the wide Box generates the same agents, without
#                              corners: generated agents -109.3 +- 0.6 at 20 000 meta-steps (clipped: -130.6)
#   log_std_init 1.2           a wider starting noise gives back the clipped Box's early speed (-152.1 @ 250
#                              against -167.5 with 0.186)
#   recheck_episodes 100       the best-agent tracker re-checks on 100 episodes (a 20-episode re-check kept a
#                              lucky agent on a held-out seed: -112.4 on fresh episodes)
# It is the study variant bound100_std12_recheck100 of benchmarks/studies/table1_mountaincar_full.yaml
# (tests/test_study.py checks that the two are the same config).
name: mountaincar_ppo_dqn_linear_wide_best
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.04   # SB3 gets lr = this / k
        kwargs: {n_steps: 8, batch_size: 8, n_epochs: 10, clip_range: 0.3, gamma: 0.0,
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
  checkpoint_every: 5000
  out_dir: runs
