# race tuning variant of configs/cartpole_a2c_dqn_linear_best.yaml: {'evaluation__episodes': 5, 'evaluation__recheck_episodes': 1}
name: a2c_n5_r1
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
        n_steps: 8
        gamma: 0.0
        ent_coef: 0.0
        policy_kwargs:
          log_std_init: -0.5
    outer:
      horizon: 16
      action_mode: absolute
      action_scale: 0.5
      scale_by_obs_bounds: true
      observation: zeros
      normalize: true
  - id: inner
    learner:
      algo: dqn
      net_arch: []
    env: CartPole-v1
  edges:
  - parent: meta
    child: inner
    strategy:
      name: full
evaluation:
  backend: vector
  episodes: 5
  recheck_episodes: 1
  final_episodes: 100
train:
  meta_steps: 2500
  checkpoint_every: 250
  out_dir: runs
