# race tuning variant of configs/cartpole_ppo_dqn_linear_best.yaml: {'evaluation__episodes': 1, 'evaluation__recheck_episodes': 1}
name: ppo_n1_r1
seed: 0
hierarchy:
  nodes:
  - id: meta
    learner:
      algo: ppo
      net_arch:
      - 64
      - 64
      learning_rate_times_k: 0.134
      kwargs:
        n_steps: 4
        batch_size: 4
        n_epochs: 20
        clip_range: 0.3
        gamma: 0.0
        ent_coef: 0.0
        policy_kwargs:
          log_std_init: 0.253
        target_kl: 0.05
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
  episodes: 1
  recheck_episodes: 1
  final_episodes: 100
train:
  meta_steps: 2500
  checkpoint_every: 250
  out_dir: runs
