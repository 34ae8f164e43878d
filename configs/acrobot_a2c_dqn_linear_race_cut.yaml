# REIN-2 for the race by inner-env steps on Acrobot-v1 (docs/record/race.md, "What we tried"):
# configs/acrobot_a2c_dqn_linear_race.yaml with its screening episodes cut at 120 steps. A failing Acrobot
# agent's episode runs the full 500 steps; an episode still running after 101 steps can no longer score
# -100, so the cut costs the screen nothing it could pass and saves up to 380 steps per failing agent. It
# does change the meta-learner's reward (every episode past 120 steps reads -120). Tuned on seeds 0-2 only
# (benchmarks/results/race_tune_acro_cap/report.md): cut 101 / 110 / 120 / 150 / 200 / 300 / none gave
# medians 7.1k / 7.7k / 7.4k / 16.0k / 18.2k / 16.8k / 27.1k; 120 has the best mean (9.0k) and worst seed (12.6k).
# A cut of 100 or less would be degenerate (a truncated episode reads >= -100 and passes every screen): refused.
# The final score and the race's referee play the real 500-step Acrobot-v1. Bundled beside acrobot_a2c_dqn_linear_race.yaml.
name: acrobot_a2c_dqn_linear_race_cut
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
  screen_max_steps: 120   # the screening cut (the final 100 episodes play the whole env)
  final_episodes: 100
train:
  meta_steps: 10000
  checkpoint_every: 250
  out_dir: runs
