"""rein2_tiers: RL agents that give birth to prepared RL agents."""
