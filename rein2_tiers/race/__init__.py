"""The race: env steps to a first confirmed solver, one referee for REIN-2 and its baselines.

``rein2 race`` (and :func:`rein2_tiers.race.run.race`) races contestants (SB3 PPO / A2C / DQN and
sb3-contrib ARS with RL Zoo settings, CMA-ES over REIN-2's Q-net, a domain-randomised PPO, and
REIN-2 from any two-tier config) on a gymnasium env or a task-family member, seed by seed, under
:class:`~rein2_tiers.race.referee.Referee`.
"""
