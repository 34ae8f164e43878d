"""Training: the round-robin schedule, best-agent tracking, checkpoints and export."""
