# How the factory's top was tuned (docs/record/factory.md, "What we tried"), seeds 0-2 only, 600 meta-steps:
# every top tried, against the frozen top and independent two-tier runs. The overrides restate each earlier
# top on today's configs/factory_cartpole.yaml (whose top is the one chosen: quiet, act_every 8, improvement).
#   rein2 study run benchmarks/studies/factory_tune.yaml --workers 2
name: factory_tune
record: ../results/factory_tune   # the committed trials.csv and report.md (docs/guide/studies.md)
factory_report: true
description: Tuning the factory's top on seeds 0-2 (600 meta-steps); the held-out study is factory_cartpole.yaml.
trials:
  # Round 1: three copies of CartPole-v1; the two-tier meta-learner's top, acting every step.
  - config: configs/factory_cartpole.yaml
    label: r1_cartpole
    seeds: [0, 1, 2]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    overrides: &loud
      nodes.leaf_a.env: CartPole-v1
      nodes.leaf_b.env: CartPole-v1
      nodes.leaf_c.env: CartPole-v1
      nodes.top.learner.kwargs.policy_kwargs.log_std_init: -0.95
      nodes.top.outer.action_scale: 1.0
      nodes.top.outer.act_every: 1
      nodes.top.outer.hold_score: mean
    variants:
      loud_top: {}
      frozen_top: {train.frozen: [top]}
  - config: configs/cartpole_ppo_dqn_best.yaml
    label: r1_two_tier
    seeds: [0, 1, 2]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    overrides: {nodes.meta.seed_name: mid, nodes.inner.seed_name: leaf}
  # Round 2: the CartPole family (long pole, strong force, high gravity); the loud top held 8 steps.
  - config: configs/factory_cartpole.yaml
    label: r2
    seeds: [0, 1, 2]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    overrides:
      nodes.top.learner.kwargs.policy_kwargs.log_std_init: -0.95
      nodes.top.outer.action_scale: 1.0
      nodes.top.outer.act_every: 1
      nodes.top.outer.hold_score: mean
    variants:
      frozen_top: {train.frozen: [top]}
      loud_hold8_mean: {nodes.top.outer.act_every: 8}
  # Round 3: a quiet top (std e^-2.5, scale 0.5): every step, held 8 steps (mean / improvement).
  - config: configs/factory_cartpole.yaml
    label: r3
    seeds: [0, 1, 2]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    variants:
      quiet: {nodes.top.outer.act_every: 1, nodes.top.outer.hold_score: mean}
      quiet_hold8: {nodes.top.outer.hold_score: mean}
      quiet_hold8_improve: {}
  - config: configs/cartpole_ppo_dqn_best.yaml
    label: r3_two_tier
    seeds: [0, 1, 2]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    overrides: {nodes.meta.seed_name: mid, nodes.inner.seed_name: leaf, nodes.inner.env.id: CartPoleFamily-v0}
    variants:
      long: {nodes.inner.env.kwargs: {length: 0.75}}
      strong: {nodes.inner.env.kwargs: {force_mag: 14.0}}
      high_gravity: {nodes.inner.env.kwargs: {gravity: 14.0}}
  # Round 4, around the chosen top: what it writes, what it observes, the middles' reward scale.
  - config: configs/factory_cartpole.yaml
    label: r4
    seeds: [0, 1, 2]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    variants:
      writes_random_46: {edges.mid_a.strategy: {name: random, size: 46}, edges.mid_b.strategy: {name: random, size: 46}, edges.mid_c.strategy: {name: random, size: 46}}
      observes_state: {nodes.top.outer.observation: state}
      middles_unnormalized: {nodes.mid_a.outer.normalize: false, nodes.mid_b.outer.normalize: false, nodes.mid_c.outer.normalize: false}
