# The factory study (docs/record/factory.md) on held-out seeds 10-15 (seeds 0-2 were for tuning; 13-15 added
# to tell the learning top from the frozen one): does each tier add to the one below, at equal inner-env steps
# per leaf?
#   rein2 study run benchmarks/studies/factory_cartpole.yaml --workers 2
# (a) the three-tier factory (configs/factory_cartpole.yaml: learning top, trainable middles)
# (b) the same middle meta-learners as independent two-tier runs, one per task
# (c) the factory with its top frozen at its initial weights
# (d) middle nodes trainable: false (only the top learns; each middle node is rolled out for its
#     horizon, here 1 step, so a top step costs what a factory step costs)
# plus the tops tried on the way (docs/record/factory.md, "The comparison at equal inner steps")
name: factory_cartpole
record: ../results/factory_cartpole   # the committed trials.csv and report.md (docs/guide/studies.md)
factory_report: true
description: Three-tier CartPole-family factory vs independent two-tier runs, frozen top and frozen middles; seeds 10-15, 1 000 meta-steps.
trials:
  - config: configs/factory_cartpole.yaml
    label: factory
    seeds: [10, 11, 12, 13, 14, 15]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 100
    paper: null
    variants:
      learning_top: {}
      frozen_top: {train.frozen: [top]}
      top_every_step: {nodes.top.outer.act_every: 1, nodes.top.outer.hold_score: mean}
  - config: configs/factory_cartpole.yaml
    label: frozen_middles
    seeds: [10, 11, 12, 13, 14, 15]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 100
    paper: null
    overrides:
      nodes.mid_a.trainable: false
      nodes.mid_b.trainable: false
      nodes.mid_c.trainable: false
      nodes.mid_a.outer.horizon: 1
      nodes.mid_b.outer.horizon: 1
      nodes.mid_c.outer.horizon: 1
      # the top is the only learner here: the two-tier meta-learner's exploration
      nodes.top.learner.kwargs.policy_kwargs.log_std_init: -0.95
      nodes.top.outer.action_scale: 1.0
      nodes.top.outer.act_every: 1
  - config: configs/cartpole_ppo_dqn_best.yaml
    label: two_tier
    seeds: [10, 11, 12, 13, 14, 15]
    meta_steps: 1000
    snapshots: [250, 1000]
    window: 100
    paper: null
    overrides: {nodes.meta.seed_name: mid, nodes.inner.seed_name: leaf, nodes.inner.env.id: CartPoleFamily-v0}
    variants:
      long: {nodes.inner.env.kwargs: {length: 0.75}}
      strong: {nodes.inner.env.kwargs: {force_mag: 14.0}}
      high_gravity: {nodes.inner.env.kwargs: {gravity: 14.0}}
