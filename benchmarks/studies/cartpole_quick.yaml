# A quick study (about a minute on 2 cores): the paper's CartPole PPO config for 100 meta-steps,
# the paper's observation against zeros, 2 seeds. `rein2 study run benchmarks/studies/cartpole_quick.yaml`
name: cartpole_quick
description: CartPole-v1, PPO -> DQN, 100 meta-steps; the paper's observation (a_t - a_t-1) against zeros.
trials:
  - config: configs/cartpole_ppo_dqn.yaml
    seeds: [0, 1]
    meta_steps: 100
    snapshots: [75, 100]
    window: 50
    variants:
      paper: {}
      zeros: {nodes.meta.outer.observation: zeros}
