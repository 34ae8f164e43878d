# REIN-2, the paper's setting: a2c meta-learner -> DQN inner-learner on MountainCar-v0.
# RBV 1 % of the Q-network's weights (random, drawn once), N = 10 greedy evaluation episodes.
# Every key is documented in docs/config.md; values left out take their documented defaults.
# gamma 0: the outer reward depends on the current action only (each step is a fresh generated agent).
# log_std_init -0.5: SB3's default std of 1 saturates many actions at the [-1, 1] bounds.
name: mountaincar_a2c_dqn
seed: 0
hierarchy:
  nodes:
    - id: meta
      learner:
        algo: a2c
        net_arch: [64, 64]
        kwargs: {n_steps: 8, learning_rate: 3.0e-3, gamma: 0.0, ent_coef: 0.0,
                 policy_kwargs: {log_std_init: -0.5}}
      outer:
        horizon: 16            # meta-steps per outer episode (the paper leaves it open)
        action_mode: offset    # weight = initial weight + scale * action (learns faster than absolute here)
        action_scale: 1.0      # action in [-1, 1]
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
