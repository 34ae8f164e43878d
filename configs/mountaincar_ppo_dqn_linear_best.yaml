# REIN-2, our best formulation (docs/record/table1.md, "What we tried"): PPO meta-learner ->
# DQN inner-learner on MountainCar-v0. Differences from mountaincar_ppo_dqn.yaml (the paper's formulation),
# each measured on the tuning seeds 0-2 (benchmarks/studies/linear_explore.yaml):
#   inner net_arch []          a linear Q-network (SB3 DQN with no hidden layer: Q = W obs + b, 2 x 3 + 3 = 9 weights)
#   strategy full              the meta-learner writes all of them (the paper: a random 1 % of a large net),
#                              so no run depends on the luck of the 99 % of weights it never writes
#   action_mode absolute       weight = scale * action: the agent owes nothing to the initialisation
#                              (with every weight of a linear argmax agent written, the scale is moot)
#   scale_by_obs_bounds        each weight's scale over half its input's bound width (MountainCar's
#                              velocity spans +-0.07: without it no linear agent reaches the flag)
#   observation zeros          the paper's a_t - a_(t-1) is sampling noise; with gamma 0 the outer MDP is a bandit
#   normalize true             rewards (score - random) / (solved - random)
#   meta-learner settings      Optuna trial 23 of benchmarks/results/tune/cartpole_ppo_linear (CartPole, seeds 0-2)
#   target_kl 0.05, trial 23   trial 5 (one epoch, lr 2.9e-2) fell to -200 for good on held-out seed 10
#                              at ~6 000 meta-steps; trial 34 with target_kl sat at -200 on 2 of the
#                              tuning seeds; trial 23 with target_kl stayed at ~-131 on all three
#                              over 5 000 meta-steps (benchmarks/studies/linear_explore_mc_stability.yaml)
name: mountaincar_ppo_dqn_linear_best
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.04   # SB3 gets lr = this / k
        kwargs: {n_steps: 8, batch_size: 8, n_epochs: 10, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: 0.186},
                 target_kl: 0.05}   # stops PPO's epochs once an update has moved too far (see below)
      outer:
        horizon: 16
        action_mode: absolute
        action_scale: 0.5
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
  episodes: 10
  recheck_episodes: 20
  final_episodes: 100
train:
  meta_steps: 150000
  checkpoint_every: 5000
  out_dir: runs
