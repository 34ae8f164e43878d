# REIN-2, our best formulation (docs/record/table1.md): PPO meta-learner -> DQN inner-learner on Acrobot-v1.
# Differences from acrobot_ppo_dqn.yaml (the paper's formulation), each measured on the tuning seeds 0-2:
#   outer.observation: zeros   the paper's a_t - a_(t-1) is sampling noise fed back into the policy;
#                              with gamma 0 the outer MDP is a bandit, so a constant input is the honest state
#   outer.action_scale: 2.0    wider reach around the initial weights
#   PPO n_steps 8 / batch 8, n_epochs 20, clip_range 0.3, log_std_init -0.95: an Optuna search (rein2 study tune)
#   outer.normalize: true      rewards in [0, 1]-ish; raw returns in the hundreds make the value loss
#                              dominate the clipped gradient norm, shrinking the policy's step
#   learner.learning_rate_times_k: 0.095   = 2.07e-3 x 46; scaled by 1/k, so a wider subset never diverges
name: acrobot_ppo_dqn_best
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: ppo
        net_arch: [64, 64]
        learning_rate_times_k: 0.095
        kwargs: {n_steps: 8, batch_size: 8, n_epochs: 20, clip_range: 0.3, gamma: 0.0,
                 ent_coef: 0.0, policy_kwargs: {log_std_init: -0.95}}
      outer:
        horizon: 16
        action_mode: offset
        action_scale: 2.0
        observation: zeros
        normalize: true        # reward (score - random) / (solved - random): keeps the value loss from
                               # eating PPO's joint gradient-norm clip (max_grad_norm 0.5)
    - id: inner
      learner: {algo: dqn}     # SB3 DQN MlpPolicy: Q-net [64, 64], SB3's initialisation
      env: Acrobot-v1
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
  meta_steps: 10000
  checkpoint_every: 250
  out_dir: runs
