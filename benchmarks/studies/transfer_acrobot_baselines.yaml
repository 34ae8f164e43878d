kind: transfer
name: transfer_acrobot_baselines
description: >
  The baseline side of the Acrobot race PAIRED with the factory's
  (benchmarks/results/transfer_acrobot_heldout/race*): every held-out acro-* member x seeds 10-15,
  budget 20 000 env steps on the new member, the race's referee at the family's -100 threshold
  (every 500 steps 10 episodes, then 100 to confirm): ARS, PPO, A2C, DQN from scratch (RL Zoo
  Acrobot-v1 settings, VecNormalize where the zoo normalises), the domain-randomised PPO of
  benchmarks/results/one_agent_acrobot zero-shot and fine-tuned. One trial = one member x algorithm
  x seed (study function race: rein2 race); the axes are in priority order (the cheap and strong
  baselines first, all 8 members of a seed before the next seed); the paired table: the report
  (study function transfer-paired).
results: transfer_acrobot_heldout/baselines
run: race
args: {env: "{member}", contestants: ["{algo}"], seeds: ["{seed}"], budget: 20000, every: 500,
       dr_model: benchmarks/results/one_agent_acrobot/acrobot, out: "{results}"}
axes:
  algo: [drppo_zero, ars, dqn, ppo, a2c, drppo_ft]
  seed: [10, 11, 12, 13, 14, 15]
  member: [acro-flip-spins, acro-reversed-spin2, acro-mirror, acro-flip-sines-light-tip,
           acro-reversed-cos1-loose, acro-short-base, acro-flip-spin2-light-base, acro-flip-cos2-far-tip]
outputs: ["{member}/{algo}_seed{seed}.json"]
expect: {budget: 20000, every: 500, env_id: AcrobotFamily-v0}
fields: {own steps: confirmed_env_steps, charged steps: confirmed_charged_steps, seconds: wall_seconds}
report: {run: transfer-paired, args: {held: benchmarks/results/transfer_acrobot_heldout, baselines: "{results}",
                                    adapt_tag: k200_sm0.5_scr2_b20000_fb_cut}}
