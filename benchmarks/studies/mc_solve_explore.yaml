# Why MountainCar's linear agents plateau at about -130, and what lifts their prepared agents past -110.
# MountainCar is deterministic given its start position, so a policy's expected score can be computed on a
# grid of starts (docs/record/table1.md, "What we tried"): "push with the velocity" scores
# -129.9, and the best linear-argmax agent found by a grid search scores -107.8, but agents drawn around it
# with noise sigma 0.03 (in action units) average -117.8 and with 0.1 -131.9. The peak is narrow, and the
# tracker's 20-episode re-check picks lucky agents (winner's curse). Variants on the tuning seeds 0-2:
#   recheck100    the best-agent re-check on 100 episodes instead of 20 (selection only)
#   std_m2/_m4    the meta-policy's exploration log_std_init -2 / -4 (argmax is scale-invariant, so a small
#                 sigma around a mean near 0 still draws every direction; near the clip bound it is local)
#   rein2 study run benchmarks/studies/mc_solve_explore.yaml --workers 2
name: mc_solve_explore
record: ../results/mc_solve_explore   # the committed trials.csv and report.md (docs/guide/studies.md)
description: MountainCar linear agents past the -130 plateau; tuning seeds 0-2, 20 000 meta-steps.
trials:
  - config: configs/mountaincar_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 20000
    snapshots: [250, 5000, 20000]
    window: 50
    variants:
      recheck100: {evaluation.recheck_episodes: 100}
      std_m2_recheck100: {evaluation.recheck_episodes: 100, nodes.meta.learner.kwargs.policy_kwargs.log_std_init: -2.0}
      std_m4_recheck100: {evaluation.recheck_episodes: 100, nodes.meta.learner.kwargs.policy_kwargs.log_std_init: -4.0}
      std_m3_recheck100: {evaluation.recheck_episodes: 100, nodes.meta.learner.kwargs.policy_kwargs.log_std_init: -3.0}
  - config: configs/mountaincar_a2c_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 20000
    snapshots: [250, 5000, 20000]
    window: 50
    variants:
      recheck100: {evaluation.recheck_episodes: 100}
      std_m4_recheck100: {evaluation.recheck_episodes: 100, nodes.meta.learner.kwargs.policy_kwargs.log_std_init: -4.0}
      std_m2_recheck100: {evaluation.recheck_episodes: 100, nodes.meta.learner.kwargs.policy_kwargs.log_std_init: -2.0}
