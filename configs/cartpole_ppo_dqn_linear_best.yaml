# REIN-2, our best formulation (docs/record/table1.md, "What we tried"): PPO meta-learner ->
# DQN inner-learner on CartPole-v1. Differences from cartpole_ppo_dqn.yaml (the paper's formulation),
# each measured on the tuning seeds 0-2 (benchmarks/studies/linear_explore.yaml):
#   inner net_arch []          a linear Q-network (SB3 DQN with no hidden layer: Q = W obs + b, 4 x 2 + 2 = 10 weights)
#   strategy full              the meta-learner writes all of them (the paper: a random 1 % of a large net),
#                              so no run depends on the luck of the 99 % of weights it never writes
#   action_mode absolute       weight = scale * action: the agent owes nothing to the initialisation
#                              (with every weight of a linear argmax agent written, the scale is moot)
#   scale_by_obs_bounds        each weight's scale over half its input's bound width (MountainCar's
#                              velocity spans +-0.07: without it no linear agent reaches the flag)
#   observation zeros          the paper's a_t - a_(t-1) is sampling noise; with gamma 0 the outer MDP is a bandit
#   normalize true             rewards (score - random) / (solved - random)
#   meta-learner settings      Optuna trial 34 of benchmarks/results/tune/cartpole_ppo_linear (CartPole, seeds 0-2)
#   target_kl 0.05             after convergence one failing sample among solvers gave an update of
#                              approx_kl ~3 000 and a collapse that never recovered (every later reward
#                              equal: no gradient); stable on CartPole seeds 0-2 at 2 500 meta-steps
name: cartpole_ppo_dqn_linear_best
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
      env: CartPole-v1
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
  meta_steps: 2500
  checkpoint_every: 250
  out_dir: runs
