kind: transfer
name: transfer_heldout_baselines
description: >
  The baseline side of the race PAIRED with the factory's: every held-out member x seeds 10-15 (the
  race's pairs), budget 20 000 env steps on the new member, the race's referee (every 500 steps 10
  episodes, then 100 to confirm): ARS, PPO, A2C, DQN from scratch (RL Zoo settings), the
  domain-randomised PPO zero-shot and fine-tuned (docs/record/transfer.md, "The CartPole hard family:
  one agent is not enough"). One trial = one member x algorithm x seed (study function race: rein2
  race); the paired table: the report (study function transfer-paired).
results: transfer_heldout/baselines
run: race
args: {env: "{member}", contestants: ["{algo}"], seeds: ["{seed}"], budget: 20000, every: 500,
       dr_model: benchmarks/results/one_agent/hard, out: "{results}"}
axes:
  algo: [drppo_zero, drppo_ft, ars, ppo, a2c, dqn]
  seed: [10, 11, 12, 13, 14, 15]
  member: [flip-angle-spin, flip-cart-angle-heavy, flip-speed-spin-jupiter, long-heavy-pole, mirror,
           reversed-angle-long, reversed-spin-weak, reversed-tiny-strong]
outputs: ["{member}/{algo}_seed{seed}.json"]
expect: {budget: 20000, every: 500}
fields: {own steps: confirmed_env_steps, charged steps: confirmed_charged_steps, seconds: wall_seconds}
report: {run: transfer-paired, args: {baselines: "{results}"}}
