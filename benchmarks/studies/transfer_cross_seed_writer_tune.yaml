kind: transfer
name: transfer_cross_seed_writer_tune
description: >
  The behaviour-writer top on tuning seeds only: a PPO top (configs/cartpole_ppo_dqn.yaml's meta-learner) whose
  action is a linear behaviour, written by the behaviour writer into leaves of seed 0 during 256 meta-steps,
  then into leaves of seeds 1 and 2 (never seen by the top), on a random 1 %, 2 % and 5 % of the [64, 64]
  Q-net (study function cross-seed-writer; docs/record/transfer.md, "A top that writes a behaviour").
  rein2 study run benchmarks/studies/transfer_cross_seed_writer_tune.yaml --results benchmarks/results --workers 2
results: cross_seed/writer_tune
run: cross-seed-writer
args: {config: configs/cartpole_ppo_dqn.yaml, fraction: "{fraction}", train_seeds: [0], test_seeds: [1, 2],
       meta_steps: 256, variant: "fraction{fraction}", out: "{results}"}
axes:
  fraction: [0.01, 0.02, 0.05]
outputs: ["fraction{fraction}.json"]
fields: {subset size: subset_size, solved: solved, transplants solved: transplant_solved, top's inner steps: train_inner_steps}
