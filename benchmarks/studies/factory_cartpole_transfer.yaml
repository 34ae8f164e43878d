# Carrying the factory to tasks it never saw (docs/record/factory.md), seeds 10-12.
# Needs the trained tops of benchmarks/studies/factory_cartpole.yaml (its factory_study run keeps
# them in benchmarks/results/factory_cartpole/models/); run from the repository root:
#   rein2 study run benchmarks/studies/factory_cartpole_transfer.yaml --workers 2
# Per held-out CartPole variant (short pole, weak force, heavy pole):
#   transfer_d     as transfer, under the top of the frozen-middles factory (the only learner there)
#   transfer       a new middle node under the trained top (frozen), which writes its learned vector
#   untrained_top  the same, under a top at its initial weights ("a middle node with untrained weights")
#   two_tier       a fresh two-tier run on the variant (same initial networks: seed_name mid / leaf)
name: factory_cartpole_transfer
record: ../results/factory_cartpole_transfer   # the committed trials.csv and report.md (docs/guide/studies.md)
factory_report: true
description: A new middle node on a held-out CartPole variant under the factory's trained top, vs an untrained top and a fresh two-tier run; seeds 10-12, 600 meta-steps.
trials:
  - config: configs/factory_cartpole_transfer.yaml
    label: transfer
    seeds: [10, 11, 12]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    overrides:
      nodes.top.learner.init_from: benchmarks/results/factory_cartpole/models/factory-learning_top-s{seed}-top.zip
    variants: &heldout
      short: {nodes.leaf_new.env.kwargs: {length: 0.3}}
      weak: {nodes.leaf_new.env.kwargs: {force_mag: 7.0}}
      heavy: {nodes.leaf_new.env.kwargs: {masspole: 0.15}}
  - config: configs/factory_cartpole_transfer.yaml
    label: untrained_top
    seeds: [10, 11, 12]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    variants: *heldout
  - config: configs/cartpole_ppo_dqn_best.yaml
    label: two_tier
    seeds: [10, 11, 12]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    overrides: {nodes.meta.seed_name: mid, nodes.inner.seed_name: leaf, nodes.inner.env.id: CartPoleFamily-v0}
    variants:
      short: {nodes.inner.env.kwargs: {length: 0.3}}
      weak: {nodes.inner.env.kwargs: {force_mag: 7.0}}
      heavy: {nodes.inner.env.kwargs: {masspole: 0.15}}
  # The same, under the top of the frozen-middles factory (condition d of factory_cartpole.yaml):
  # there the top is the only learner, so its vector carries everything the factory learned.
  - config: configs/factory_cartpole_transfer.yaml
    label: transfer_d
    seeds: [10, 11, 12]
    meta_steps: 600
    snapshots: [150, 600]
    window: 100
    paper: null
    overrides:
      nodes.top.learner.init_from: benchmarks/results/factory_cartpole/models/frozen_middles-base-s{seed}-top.zip
      nodes.top.learner.kwargs.policy_kwargs.log_std_init: -0.95
      nodes.top.outer.action_scale: 1.0
      nodes.top.outer.act_every: 1
    variants: *heldout
