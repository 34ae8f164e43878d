# REIN-2 on CartPole-v1, PPO meta-learner, a wider action Box (docs/record/table1.md, "What we tried"):
# cartpole_ppo_dqn_linear_best.yaml with two changes, measured on the tuning seeds 0-2
# (benchmarks/studies/cp_robust_explore.yaml):
#   outer.action_bound 2       the action Box is +-2, not +-1. At the start (std 1.29) 12 % of the weights
#                              clip instead of 44 %, so fewer early agents are corner (bang-bang) ones.
#                              The runs still end in a corner (the final means lie past the bound in 8-10
#                              of the 10 weights), a different one: on held-out seed 10 the +-1 config froze
#                              on a 430 corner agent, this one on a solver (why is not established).
#                              Tuning seeds: 259.3 / 499.8 / 500.0 at 75 / 1 000 / 2 500 (the +-1 Box:
#                              247.2 / 500.0 / 500.0); +-4 cost the early cell (127.0 at 75)
#   recheck_episodes 100       the best-agent tracker re-checks on 100 episodes: with 20, seed 0 kept an
#                              agent that scored 500 on its 20 and 457.8 on 100 fresh episodes
# It is the study variant bound2_recheck100 of benchmarks/studies/table1_cartpole.yaml
# (tests/test_study.py checks that the two are the same config).
name: cartpole_ppo_dqn_linear_wide_best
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
                 target_kl: 0.05}   # stops PPO's epochs once an update has moved too far
      outer:
        horizon: 16
        action_mode: absolute
        action_scale: 0.5
        action_bound: 2.0   # a Box of +-2, not +-1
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
