"""The Python API: train a hierarchy, evaluate a prepared agent."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rein2_tiers import registry
from rein2_tiers.config import RunConfig, load_config
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import Backend
from rein2_tiers.training.export import RunResult
from rein2_tiers.training.trainer import Trainer


def with_overrides(
    cfg: RunConfig, *, seed: int | None = None, meta_steps: int | None = None, backend: str | None = None
) -> RunConfig:
    """A copy of ``cfg`` with the CLI's overrides applied."""
    if seed is not None:
        cfg = cfg.model_copy(update={"seed": seed})
    if meta_steps is not None:
        cfg = cfg.model_copy(update={"train": cfg.train.model_copy(update={"meta_steps": meta_steps})})
    if backend is not None:
        cfg = cfg.model_copy(update={"evaluation": cfg.evaluation.model_copy(update={"backend": backend})})
    return cfg


def new_run_dir(cfg: RunConfig, out_dir: str | Path | None = None) -> Path:
    """``out_dir/name``, or ``name_1``, ``name_2``... so a finished run is never overwritten."""
    base = Path(out_dir if out_dir is not None else cfg.train.out_dir)
    path, n = base / cfg.name, 0
    while path.exists():
        n += 1
        path = base / f"{cfg.name}_{n}"
    path.mkdir(parents=True)
    return path


def train(
    config: RunConfig | str | Path,
    *,
    out_dir: str | Path | None = None,
    resume: str | Path | None = None,
    backend: Backend | None = None,
) -> RunResult:
    """Train every learning node of the hierarchy and export the prepared agents.

    Args:
        config: a RunConfig or the path of a YAML file.
        out_dir: parent of the run directory (default: ``config.train.out_dir``).
        resume: an existing run directory to continue from its last checkpoint.
        backend: an evaluation backend instance (default: the one the config names).

    Examples:
        >>> from rein2_tiers import train
        >>> result = train("configs/tiny_two_tier.yaml", out_dir="/tmp/rein2-doctest")  # doctest: +SKIP
        >>> print(result.summary())  # doctest: +SKIP
    """
    cfg = config if isinstance(config, RunConfig) else load_config(config)
    if resume is not None:
        run_dir = Path(resume)
        if not run_dir.is_dir():
            raise ConfigError("--resume", f"no run directory at {run_dir}")
    else:
        run_dir = new_run_dir(cfg, out_dir)
    trainer = Trainer(cfg, run_dir, backend)
    try:
        if resume is not None:
            trainer.restore()
        return trainer.run(cfg.train.meta_steps)
    finally:
        trainer.close()


def evaluate_prepared(
    path: str | Path, env_id: str, episodes: int = 100, seed: int = 0, algo: str = "dqn"
) -> tuple[float, float]:
    """Mean and std of a saved SB3 agent's return, with SB3's own ``evaluate_policy``."""
    import gymnasium as gym
    from stable_baselines3.common.evaluation import evaluate_policy

    model = registry.resolve("algorithm", algo).load(str(path), device="cpu")
    env = gym.make(env_id)
    env.reset(seed=seed)
    rewards, _ = evaluate_policy(
        model, env, n_eval_episodes=episodes, deterministic=True, return_episode_rewards=True
    )
    return float(np.mean(rewards)), float(np.std(rewards))
