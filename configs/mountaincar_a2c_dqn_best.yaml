# REIN-2, our best formulation (docs/record/table1.md): A2C meta-learner -> DQN inner-learner on MountainCar-v0.
# Differences from mountaincar_ppo_dqn.yaml (the paper's formulation), each measured on the tuning seeds 0-2:
#   outer.observation: zeros   the paper's a_t - a_(t-1) is sampling noise fed back into the policy;
#                              with gamma 0 the outer MDP is a bandit, so a constant input is the honest state
#   outer.action_scale: 2.0    wider reach around the initial weights
#   log_std_init -0.95 (from the PPO Optuna study), A2C n_steps 8 as in the paper-faithful config
#   outer.normalize: true      rewards in [0, 1]-ish; raw returns in the hundreds make the value loss
#                              dominate the clipped gradient norm, shrinking the policy's step
#   learner.learning_rate_times_k: 0.046   = 1e-3 x 46 (3e-3 was faster on seeds 0 and 1 but stalled on seed 2)
name: mountaincar_a2c_dqn_best
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: a2c
        net_arch: [64, 64]
        learning_rate_times_k: 0.046
        kwargs: {n_steps: 8, gamma: 0.0, ent_coef: 0.0, policy_kwargs: {log_std_init: -0.95}}
      outer:
        horizon: 16
        action_mode: offset
        action_scale: 2.0
        observation: zeros
        normalize: true        # reward (score - random) / (solved - random): keeps the value loss from
                               # eating A2C's joint gradient-norm clip (max_grad_norm 0.5)
    - id: inner
      learner: {algo: dqn}     # SB3 DQN MlpPolicy: Q-net [64, 64], SB3's initialisation
      env: MountainCar-v0
  edges:
    - parent: meta
      child: inner
      strategy: {name: random, fraction: 0.01}   # the paper's RBV 1 %
evaluation:
  backend: vector
  episodes: 10
  recheck_episodes: 20
  final_episodes: 100
train:
  meta_steps: 150000
  checkpoint_every: 250
  out_dir: runs
