# AMSGrad (cp_adam_silence.yaml: it removed CartPole PPO's post-silence collapses) on the Acrobot PPO linear
# config, tuning seeds 0-2, the paper's 10 000 meta-steps: does it cost Acrobot anything?
#   rein2 study run benchmarks/studies/acrobot_adam_silence.yaml --workers 2
name: acrobot_adam_silence
record: ../results/acrobot_adam_silence   # the committed trials.csv and report.md (docs/guide/studies.md)
description: Acrobot PPO linear with AMSGrad; seeds 0-2, 10 000 meta-steps.
trials:
  - config: configs/acrobot_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 10000
    snapshots: [700, 3500, 10000]
    window: 50
    variants:
      amsgrad: {nodes.meta.learner.kwargs.policy_kwargs.optimizer_kwargs: {amsgrad: true, eps: 1.0e-5}}
  # The same config without AMSGrad to 700 meta-steps on this machine: a same-machine reference for the
  # 700 cell (acrobot_bound_explore.yaml's bundled-config runs ran elsewhere).
  - config: configs/acrobot_ppo_dqn_linear_best.yaml
    seeds: [0, 1, 2]
    meta_steps: 700
    snapshots: [250, 700]
    window: 50
    variants:
      base: {}
