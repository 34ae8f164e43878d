# REIN-2 for the race by inner-env steps (docs/record/race.md, "What we tried"): A2C meta-learner ->
# linear DQN inner agent on CartPole-v1. configs/cartpole_a2c_dqn_linear_best.yaml with four changes,
# each measured on the tuning seeds 0-2 only (benchmarks/results/race_tune/report.md):
#   evaluation.episodes 1          N = 1 screening episode per generated agent (the best: 10); a lucky
#                                  agent costs the referee's 100-episode confirmation, not REIN-2's steps
#   evaluation.recheck_episodes 1  the loop's re-check of a new best: 1 episode (20 cost 28k of the 73k
#                                  inner steps of seed 0); the race's 100-episode confirmation is the gate
#   log_std_init 0.0               a wider first search (std 1.0, was 0.61): with every weight of a linear
#                                  argmax agent written, the first draws are random linear controllers,
#                                  and a fair share of those balance the pole
#   n_steps 4                      A2C updates after 4 meta-steps (was 8)
# Bundled beside the *_linear_best config (kept for Table 1): this one is for the race only; its Table 1
# cells were not measured.
name: cartpole_a2c_dqn_linear_race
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
  recheck_episodes: 1
  final_episodes: 100
train:
  meta_steps: 2500
  checkpoint_every: 250
  out_dir: runs
