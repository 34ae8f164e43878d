# REIN-2 for the race by inner-env steps, with no re-check: configs/cartpole_a2c_dqn_linear_race.yaml
# with one change, measured on the tuning seeds 0-2 only (docs/record/race.md, "The hand-over"):
#   evaluation.recheck_episodes 0  the loop keeps the best screened agent without re-scoring it. In the
#                                  race the referee's 100-episode confirmation is the gate, so the 1-episode
#                                  re-check only cost each new best 500 steps: confirmed median 1.0k on
#                                  seeds 0-2 (3.2k / 1.0k / 0.5k), against 1.8k (4.9k / 1.8k / 1.0k).
#                                  The meta-learner trains on the same rewards either way.
# Bundled beside cartpole_a2c_dqn_linear_race.yaml; its Table 1 cells were not measured.
name: cartpole_a2c_dqn_linear_race_norecheck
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
  final_episodes: 100
train:
  meta_steps: 2500
  checkpoint_every: 250
  out_dir: runs
