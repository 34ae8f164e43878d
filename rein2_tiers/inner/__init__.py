"""Inner environments as arrays: classic-control physics and seeded episode batches (numpy + gymnasium)."""

from rein2_tiers.inner.batch import EpisodeBatch, GymEpisodeBatch, has_native_batch, make_episode_batch

__all__ = ["EpisodeBatch", "GymEpisodeBatch", "has_native_batch", "make_episode_batch"]
