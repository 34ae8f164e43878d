"""The paper's published numbers (REIN-2, Table 1), and the envs' solve thresholds read from their specs.

Table 1 reports, for 3 seeds, the mean score of the *generated* agents at three meta-step
snapshots per env. ``PAPER_TABLE1[(env_id, algo)][meta_step]`` is that cell; ``algo`` is the
meta-learner (``"PPO"`` or ``"A2C"``, both with a DQN inner-learner). The paper's baselines (the
meta-learner's algorithm trained alone on the env, at the same snapshot numbers read as its own
steps) are in ``PAPER_BASELINES``.
"""

from __future__ import annotations

PAPER_TABLE1: dict[tuple[str, str], dict[int, float]] = {
    ("CartPole-v1", "PPO"): {75: 207.2, 1000: 439.68, 2500: 466.96},
    ("Acrobot-v1", "PPO"): {700: -425.43, 3500: -257.76, 10000: -94.05},
    ("MountainCar-v0", "PPO"): {250: -186.03, 70000: -177.64, 150000: -140.87},
    ("CartPole-v1", "A2C"): {75: 66.76, 1000: 146.86, 2500: 203.85},
    ("Acrobot-v1", "A2C"): {700: -454.77, 3500: -500.0, 10000: -344.33},
    ("MountainCar-v0", "A2C"): {250: -188.27, 70000: -127.52, 150000: -122.37},
}
"""REIN-2 (PPO + DQN) and REIN-2 (A2C + DQN): mean generated-agent score at each snapshot."""

PAPER_BASELINES: dict[tuple[str, str], dict[int, float]] = {
    ("CartPole-v1", "PPO"): {75: 22.45, 1000: 30.76, 2500: 49.64},
    ("CartPole-v1", "A2C"): {75: 24.82, 1000: 17.33, 2500: 53.56},
    ("MountainCar-v0", "PPO"): {250: -200.0, 70000: -200.0, 150000: -200.0},
    ("MountainCar-v0", "A2C"): {250: -200.0, 70000: -200.0, 150000: -200.0},
}
"""The paper's PPO and A2C trained alone (as reported in the paper's text)."""


def solve_threshold(env_id: str) -> float | None:
    """The env spec's ``reward_threshold`` (None: no spec, or none set): a prepared agent solves the
    env when its mean over 100 fresh episodes reaches it. CartPole-v1 475, Acrobot-v1 -100,
    MountainCar-v0 -110; the families registered with their base env's."""
    import gymnasium as gym  # here, so that reading the config stays light

    try:
        threshold = gym.spec(env_id.split(":", 1)[-1]).reward_threshold
    except gym.error.Error:
        return None
    return None if threshold is None else float(threshold)


_ENV_ALIASES = {"cartpole": "CartPole-v1", "acrobot": "Acrobot-v1", "mountaincar": "MountainCar-v0"}


def paper_key(text: str) -> tuple[str, str] | None:
    """``"CartPole-v1/PPO"`` (or ``cartpole/ppo``) -> ``("CartPole-v1", "PPO")``; None if unknown."""
    env, sep, algo = text.partition("/")
    if not sep:
        return None
    env_id = _ENV_ALIASES.get(env.lower().split("-")[0], env)
    key = (env_id, algo.upper())
    return key if key in PAPER_TABLE1 else None


def paper_keys() -> list[str]:
    """Every valid ``ENV/ALGO`` key, for error messages."""
    return [f"{env}/{algo}" for env, algo in PAPER_TABLE1]
