# Does the wide action Box that lifts MountainCar off its clip corner (benchmarks/studies/mc_bound_explore.yaml)
# also help, or harm, the CartPole linear configs? And two remedies for held-out seed 10's PPO prepared agent.
# Tuning seeds 0-2, the full 2 500 meta-steps. The bound-1 baselines on the same seeds:
# linear_explore_stability.yaml (target_kl_005 = the CartPole PPO config) and linear_explore_perenv.yaml (the
# A2C config). Acrobot was not tried.
#   rein2 study run benchmarks/studies/linear_bound_explore.yaml --workers 2
name: linear_bound_explore
record: ../results/linear_bound_explore   # the committed trials.csv and report.md (docs/guide/studies.md)
description: The CartPole linear configs with outer.action_bound 100; tuning seeds 0-2.
trials:
  - config: configs/cartpole_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      bound100: {nodes.meta.outer.action_bound: 100.0}
      # the tracker keeps the first agent that re-checks at 500 (a tie never replaces it), and 500 on 20
      # episodes does not make a solver (prepared 450.7 above): re-check on 100 (selection only)
      recheck100: {evaluation.recheck_episodes: 100}
      # MountainCar's wide-Box config (mc_bound_std.yaml): a wider starting noise gave back the early speed.
      # Held-out seed 10's prepared agent (428.2) sits in a corner: 3 of its 4 Q-differences saturated
      bound100_std12_recheck100: {nodes.meta.outer.action_bound: 100.0, evaluation.recheck_episodes: 100,
                                  nodes.meta.learner.kwargs.policy_kwargs.log_std_init: 1.2}
      # held-out seed 10 narrowed onto a ~430 agent under target_kl 0.05 (the run without target_kl prepared
      # 497.5 there but collapsed on seed 11): a looser bound on each update
      target_kl_01: {nodes.meta.learner.kwargs.target_kl: 0.1}
  - config: configs/cartpole_a2c_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      bound100: {nodes.meta.outer.action_bound: 100.0}
