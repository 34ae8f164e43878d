# REIN-2, our best formulation (docs/record/table1.md, "What we tried"): A2C meta-learner ->
# DQN inner-learner on MountainCar-v0. Differences from mountaincar_a2c_dqn.yaml (the paper's formulation),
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
#   meta-learner settings      A2C's learning rate, n_steps and log_std_init picked on CartPole seeds 0-2
name: mountaincar_a2c_dqn_linear_best
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: a2c
        net_arch: [64, 64]
        learning_rate_times_k: 0.04   # SB3 gets lr = this / k
        kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.5}}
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
