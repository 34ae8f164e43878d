# CartPole linear configs on the tuning seeds 0-2 at the paper's 2 500 meta-steps: what might fix the two
# held-out misses without costing the early cells.
#  - PPO seed 10 prepared 428.2: its means drifted past the clip bound and every sample became the same
#    corner agent (3 of 4 Q-difference weights at the bound), so the advantages carried no signal.
#    A Box a little wider than 1 (MountainCar's 100 cost CartPole its 75 cell), and PPO without
#    advantage normalisation (in a rollout of 4 equal rewards, normalising blows the residuals up to unit
#    size: the source of the post-convergence collapse that target_kl was added to bound).
#  - A2C n_steps 4 slipped at 2 500 (seed 11: 500 -> 368): a wider Box, and RMSprop's eps raised so
#    that the tiny gradients left after convergence stay tiny steps instead of lr-sized ones.
# Outcome (docs/record/table1.md, "What we tried"): bound2_recheck100 carried to the held-out seeds;
# without advantage normalisation PPO collapsed anyway; the larger RMSprop eps slowed A2C's start.
#   rein2 study run benchmarks/studies/cp_robust_explore.yaml --workers 2
name: cp_robust_explore
record: ../results/cp_robust_explore   # the committed trials.csv and report.md (docs/guide/studies.md)
description: CartPole linear PPO / A2C (n_steps 4) at 2 500 meta-steps; Box width, advantage normalisation, RMSprop eps; seeds 0-2.
trials:
  - config: configs/cartpole_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      bound2: {nodes.meta.outer.action_bound: 2.0}
      bound4: {nodes.meta.outer.action_bound: 4.0}
      # bound2's learning with the 100-episode re-check (bound2 kept a 20-episode-lucky 457.8 agent on seed 0)
      bound2_recheck100: {nodes.meta.outer.action_bound: 2.0, evaluation.recheck_episodes: 100}
      noadvnorm: {nodes.meta.learner.kwargs.normalize_advantage: false}
      noadvnorm_nokl: {nodes.meta.learner.kwargs: {n_steps: 4, batch_size: 4, n_epochs: 20, clip_range: 0.3,
                                                   gamma: 0.0, ent_coef: 0.0, normalize_advantage: false,
                                                   policy_kwargs: {log_std_init: 0.253}}}
  - config: configs/cartpole_a2c_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      n4_bound2: {nodes.meta.learner.kwargs.n_steps: 4, nodes.meta.outer.action_bound: 2.0}
      n4_bound4: {nodes.meta.learner.kwargs.n_steps: 4, nodes.meta.outer.action_bound: 4.0}
      n4_rmseps3: {nodes.meta.learner.kwargs.n_steps: 4, nodes.meta.learner.kwargs.rms_prop_eps: 0.001}
      n4_rmseps2: {nodes.meta.learner.kwargs.n_steps: 4, nodes.meta.learner.kwargs.rms_prop_eps: 0.01}
