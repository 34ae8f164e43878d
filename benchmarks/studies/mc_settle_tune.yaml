# MountainCar-v0 at the paper's 150 000 meta-steps, tuning seeds 0-2: can the wide-Box configs keep their
# generated agents near -110 to the end? On fresh seeds 100-109 the PPO wide config's agents drifted back after
# 70 000 meta-steps (two seeds to -200, one right after a single update with a large KL) and half the A2C runs sat at
# -200 from the start (docs/record/table1.md). Each variant is fixed before any run:
#   pop             8 agents scored per SB3 step (train.n_envs 8, n_steps 1): the same update as n_steps 8 on
#                   one env, 2.7x the meta-steps per second (one backend call for the 8 agents)
#   decay0          learner.learning_rate_decay_to 0: the learning rate falls linearly to 0 by the last meta-step
#   std12           A2C starts as wide as the PPO config (log_std_init 1.2)
#   rein2 study run benchmarks/studies/mc_settle_tune.yaml --workers 2
name: mc_settle_tune
record: ../results/mc_settle_tune
description: MountainCar-v0 wide-Box configs at 150 000 meta-steps on the tuning seeds 0-2, with a decaying learning rate (and a wider A2C start).
trials:
  - config: configs/mountaincar_ppo_dqn_linear_wide_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
    variants:
      pop_decay0: {train.n_envs: 8, nodes.meta.learner.kwargs.n_steps: 1,
                   nodes.meta.learner.learning_rate_decay_to: 0.0}
  - config: configs/mountaincar_a2c_dqn_linear_wide_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
    variants:
      pop_std12_decay0: {train.n_envs: 8, nodes.meta.learner.kwargs.n_steps: 1,
                         nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 1.2,
                         nodes.meta.learner.learning_rate_decay_to: 0.0}
  # after the runs above: A2C's seed 0 was still at -135.3 at 70 000; twice the learning rate, the same decay
  - config: configs/mountaincar_a2c_dqn_linear_wide_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 150000
    snapshots: [250, 70000, 150000]
    window: 50
    window_kind: trailing
    variants:
      pop_std12_lr2_decay0: {train.n_envs: 8, nodes.meta.learner.kwargs.n_steps: 1,
                             nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 1.2,
                             nodes.meta.learner.learning_rate_times_k: 0.08,
                             nodes.meta.learner.learning_rate_decay_to: 0.0}
