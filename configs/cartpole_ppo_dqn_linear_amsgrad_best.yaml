# REIN-2 on CartPole-v1, PPO meta-learner: cartpole_ppo_dqn_linear_recheck100_best.yaml (the +-1 action Box,
# 100-episode re-checks) with PPO's Adam switched to AMSGrad (docs/record/table1.md, "Fresh seeds
# 20-32 and 40-47"). Once every sampled agent solves, every reward is equal and the gradients are 0 for
# hundreds of meta-steps; Adam's second-moment estimate decays meanwhile, so the first non-zero gradient
# moves every weight by up to ~3 x lr at once (approx_kl up to 306 on one update), before target_kl is
# measured, and the generated agents can collapse. AMSGrad keeps the largest second moment seen. It changes
# nothing while the gradients grow (the first ~1 000 meta-steps are the same as without it), and on the fresh
# seeds 40-47 (benchmarks/studies/cp_adam_silence.yaml) it removed the collapses: 0 of 8 runs with a 250-step
# block below 479 after meta-step 250, against 2 of 8 without it (blocks of 147 and 59). Tuning seeds 0-2:
# 247.8 / 500.0 / 500.0 at 75 / 1 000 / 2 500, 3 solvers; held-out seeds 10-12: 271.4 / 500.0 / 500.0,
# prepared 500.0, 500.0, 500.0. It is the study variant recheck100_amsgrad of
# benchmarks/studies/table1_cartpole.yaml (tests/test_study.py checks that they are the same config).
name: cartpole_ppo_dqn_linear_amsgrad_best
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.134   # SB3 gets lr = this / k
        kwargs: {n_steps: 4, batch_size: 4, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0,
                 policy_kwargs: {log_std_init: 0.253,
                                 # AMSGrad: no step of up to 3 x lr in every weight after a silence
                                 optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}},   # eps: SB3's PPO default
                 target_kl: 0.05}   # stops PPO's epochs once an update has moved too far (see cartpole_ppo_dqn_linear_best.yaml)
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
  episodes: 10
  recheck_episodes: 100   # the best-agent tracker re-checks on 100 episodes, not 20
  final_episodes: 100
train:
  meta_steps: 2500
  checkpoint_every: 250
  out_dir: runs
