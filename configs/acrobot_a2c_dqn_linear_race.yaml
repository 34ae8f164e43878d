# REIN-2 for the race by inner-env steps (docs/record/race.md, "What we tried"): A2C
# meta-learner -> linear DQN inner agent on Acrobot-v1. configs/acrobot_a2c_dqn_linear_best.yaml with the
# four changes of configs/cartpole_a2c_dqn_linear_race.yaml (picked on CartPole seeds 0-2), measured on
# Acrobot's tuning seeds 0-2 (benchmarks/results/race_tune/report.md, acro_a2c_n1_r1_std0_ns4):
#   evaluation.episodes 1          N = 1 screening episode per generated agent (the best: 10)
#   evaluation.recheck_episodes 1  1-episode re-checks of a new best (the best: 20)
#   log_std_init 0.0               a wider first search (the best: -0.5)
#   n_steps 4                      A2C updates after 4 meta-steps (the best: 8)
# Bundled beside the *_linear_best config (kept for Table 1): for the race only; Table 1 not measured.
name: acrobot_a2c_dqn_linear_race
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: a2c
        net_arch: [64, 64]
        learning_rate_times_k: 0.04   # SB3 gets lr = this / k
        kwargs: {n_steps: 4, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: 0.0}}
      outer:
        horizon: 16
        action_mode: absolute
        action_scale: 2.0
        scale_by_obs_bounds: false
        observation: zeros
        normalize: true
    - id: inner
      learner: {algo: dqn, net_arch: []}   # a linear Q-network
      env: Acrobot-v1
  edges:
    - parent: meta
      child: inner
      strategy: {name: full}
evaluation:
  backend: vector
  episodes: 1
  recheck_episodes: 1
  final_episodes: 100
train:
  meta_steps: 10000
  checkpoint_every: 250
  out_dir: runs
