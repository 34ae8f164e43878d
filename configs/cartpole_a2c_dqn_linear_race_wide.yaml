# REIN-2 for the race, all-in: configs/cartpole_a2c_dqn_linear_race_norecheck.yaml with one change,
# chosen on the tuning seeds 0-2 only (docs/record/race.md, "Screening from wider starts"):
#   evaluation.screen_reset_bounds [-0.2, 0.2]  screening episodes start in [-0.2, 0.2] instead of
#                                  CartPole's [-0.05, 0.05]: the generator's reward and its hits come
#                                  from harder starts, which agents that only balance from easy states
#                                  fail more often than solvers. The referee plays CartPole as it is.
#                                  Widths 0.08-0.5 tried; 0.1-0.3 handed over no false candidate on any
#                                  seed, 0.2 is the middle of that range. Seeds 0-2: all-in 51.7k / 53.8k /
#                                  54.0k against 133.3k / 53.7k / 49.0k; confirmed 1.2k / 1.0k / 0.5k.
# Bundled beside cartpole_a2c_dqn_linear_race_norecheck.yaml; its Table 1 cells were not measured.
name: cartpole_a2c_dqn_linear_race_wide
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
        action_scale: 0.5
        scale_by_obs_bounds: true
        observation: zeros
        normalize: true
    - id: inner
      learner: {algo: dqn, net_arch: []}   # a linear Q-network
      env: CartPole-v1
  edges:
    - parent: meta
      child: inner
      strategy: {name: full}
evaluation:
  backend: vector
  episodes: 1
  recheck_episodes: 0
  screen_reset_bounds: [-0.2, 0.2]
  final_episodes: 100
train:
  meta_steps: 2500
  checkpoint_every: 250
  out_dir: runs
