# REIN-2 for the race by inner-env steps on MountainCar: configs/mountaincar_ppo_dqn_linear_wide_best.yaml
# with three changes, chosen among 13 variants on the tuning seeds 0-2 only (docs/record/race_mountaincar.md;
# benchmarks/results/race_tune_mountaincar/report.md):
#   evaluation.recheck_episodes 0  the loop keeps the best screened agent without re-scoring it on 100
#                                  episodes: in the race the referee's 100-episode confirmation is the
#                                  gate, and the re-checks were up to three quarters of the charged steps
#   evaluation.episodes 3          N = 3 screening episodes per generated agent (was 10)
#   evaluation.screen_max_steps 150  a screening episode still running after 150 steps stops there (an
#                                  agent that needs 150 steps cannot average -110 on it); the final score
#                                  and the referee play whole episodes
# Confirmed on seeds 0-2: 140.3k median (140.3k / 158.7k / 70.7k), against 885.0k for the *_wide_best
# config. Bundled beside the *_wide_best config (kept for Table 1); its Table 1 cells were not measured.
name: mountaincar_ppo_dqn_linear_wide_race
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
  episodes: 3
  recheck_episodes: 0
  screen_max_steps: 150
  final_episodes: 100
train:
  meta_steps: 150000
  checkpoint_every: 5000
  out_dir: runs
