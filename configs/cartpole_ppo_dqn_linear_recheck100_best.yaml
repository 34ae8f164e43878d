# REIN-2 on CartPole-v1, PPO meta-learner: cartpole_ppo_dqn_linear_best.yaml (the +-1 action Box) with one
# change, the best-agent tracker's re-check on 100 episodes instead of 20 (docs/record/table1.md, "Fresh seeds
# 20-32 and 40-47"). Selection only: the generated agents are the same. With 20, a seed can keep an early
# agent that scored 500 on its 20 episodes and 370.8 on 100 fresh ones (fresh seed 26). On the fresh seeds
# 20-32 (benchmarks/studies/cp_box_seeds.yaml, nothing tuned): 284.8 / 490.3 / 500.0 at 75 / 1 000 / 2 500 and
# 13 solvers in 13; on the held-out seeds 10-12: 271.4 / 478.7 / 479.1, prepared 423.2, 500.0, 500.0
# (seed 10 generated no solver). It is the study variant recheck100 of benchmarks/studies/table1_cartpole.yaml
# and cp_box_seeds.yaml (tests/test_study.py checks that they are the same config).
name: cartpole_ppo_dqn_linear_recheck100_best
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.134   # SB3 gets lr = this / k
        kwargs: {n_steps: 4, batch_size: 4, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: 0.253},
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
