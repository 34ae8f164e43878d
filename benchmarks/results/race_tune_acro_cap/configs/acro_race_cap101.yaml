# configs/acrobot_a2c_dqn_linear_race.yaml with screening episodes cut at 101 steps (the referee plays the real 500-step env)
name: acro_race_cap101
seed: 0
hierarchy:
  nodes:
  - id: meta
    learner:
      algo: a2c
      net_arch:
      - 64
      - 64
      learning_rate_times_k: 0.04
      kwargs:
        n_steps: 4
        gamma: 0.0
        ent_coef: 0.0
        policy_kwargs:
          log_std_init: 0.0
    outer:
      horizon: 16
      action_mode: absolute
      action_scale: 2.0
      scale_by_obs_bounds: false
      observation: zeros
      normalize: true
  - id: inner
    learner:
      algo: dqn
      net_arch: []
    env:
      id: Acrobot-v1
      kwargs:
        max_episode_steps: 101
  edges:
  - parent: meta
    child: inner
    strategy:
      name: full
evaluation:
  backend: vector
  episodes: 1
  recheck_episodes: 1
  final_episodes: 100
train:
  meta_steps: 10000
  checkpoint_every: 250
  out_dir: runs
