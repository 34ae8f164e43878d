# PPO's first step after a long silence (docs/record/table1.md, "Fresh seeds 20-32 and 40-47"): once every
# sampled agent solves, every reward is equal and PPO's gradients are exactly 0 for hundreds of meta-steps.
# Adam's second-moment estimate decays meanwhile (to ~2 % over 3 750 zero-gradient steps), so the first
# non-zero gradient is divided by a shrunken sqrt(v): a step of up to ~3 x lr in every weight at once, taken
# before target_kl is measured. AMSGrad keeps the largest second moment seen, so that step stays small.
# Tuning seeds 0-2 first, at the paper's 2 500 meta-steps, on both bundled CartPole PPO linear configs.
# Outcome (docs/record/table1.md, "Fresh seeds 20-32 and 40-47"): no cost on the tuning seeds;
# on the fresh seeds 40-47 no collapse with AMSGrad, 2 of 8 without; bundled as
# configs/cartpole_ppo_dqn_linear_amsgrad_best.yaml.
#   rein2 study run benchmarks/studies/cp_adam_silence.yaml --workers 2
name: cp_adam_silence
record: ../results/cp_adam_silence   # the committed trials.csv and report.md (docs/guide/studies.md)
description: CartPole PPO linear (+-1 recheck100, +-2) with AMSGrad, against the post-silence collapse; seeds 0-2.
trials:
  - config: configs/cartpole_ppo_dqn_linear_recheck100_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      amsgrad: {nodes.meta.learner.kwargs.policy_kwargs.optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}}
  - config: configs/cartpole_ppo_dqn_linear_wide_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      amsgrad: {nodes.meta.learner.kwargs.policy_kwargs.optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}}
  # The mechanism, on the one non-tuning seed where a collapse was seen (cp_box_seeds: the +-2 config's
  # seed 23 fell from 500 to ~40 at meta-step ~1 100). A diagnosis of the cause, not a tuning run: the
  # verdict on AMSGrad comes from the tuning seeds above and the fresh seeds below.
  - config: configs/cartpole_ppo_dqn_linear_wide_best.yaml
    seeds: [23]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      base: {}
      amsgrad: {nodes.meta.learner.kwargs.policy_kwargs.optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}}
  # Fresh seeds no run had used (40-47), the bundled +-1 recheck100 config with and without AMSGrad.
  - config: configs/cartpole_ppo_dqn_linear_recheck100_best.yaml
    seeds: [40, 41, 42, 43, 44, 45, 46, 47]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      base: {}
      amsgrad: {nodes.meta.learner.kwargs.policy_kwargs.optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}}
  # A2C's RMSprop decays its second moment too (alpha 0.99: far faster than Adam's beta2). SB3 replaces
  # A2C's optimizer_kwargs whenever use_rms_prop is on, so AMSGrad means Adam here: a different optimizer,
  # not only a different denominator. Tuning seeds 0-2, for the bundled config and its n_steps 4 variant
  # (which slipped from 500 to 368 at 2 500 on held-out seed 11).
  - config: configs/cartpole_a2c_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 2500
    snapshots: [75, 1000, 2500]
    window: 50
    variants:
      amsgrad: {nodes.meta.learner.kwargs.use_rms_prop: false,
                nodes.meta.learner.kwargs.policy_kwargs.optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}}
      n4_amsgrad: {nodes.meta.learner.kwargs.n_steps: 4, nodes.meta.learner.kwargs.use_rms_prop: false,
                   nodes.meta.learner.kwargs.policy_kwargs.optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}}
