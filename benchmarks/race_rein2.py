"""The race's REIN-2 contestant: a bundled (or ``--rein2-config``) linear config on the referee's clock.

Every inner step the run's evaluation backend plays is charged (a :class:`CountingBackend` under
it); a generated agent whose own screening mean reaches the threshold plays the referee's 100
episodes. Imported through ``benchmarks/race.py``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from race_referee import NumpyQNet, Referee, Solved
from stable_baselines3.common.callbacks import BaseCallback

# REIN-2 itself, on the same clock: the bundled linear formulation
# (configs/<env>_<algo>_dqn_<formulation>.yaml); ``_wide``: the wide-action-Box one (MountainCar, and
# CartPole's PPO).
REIN2 = {
    "rein2_ppo": ("ppo", "linear_best"),
    "rein2_a2c": ("a2c", "linear_best"),
    "rein2_ppo_wide": ("ppo", "linear_wide_best"),
    "rein2_a2c_wide": ("a2c", "linear_wide_best"),
    "rein2_a2c_race": ("a2c", "linear_race"),  # N = 1, for this race (configs/cartpole_a2c_dqn_linear_race)
}
# Further REIN-2 configs raced by name (``--rein2-config NAME=PATH``), e.g. variants in a study.
EXTRA_REIN2: dict[str, Path] = {}
ENV_STEM = {"CartPole-v1": "cartpole", "Acrobot-v1": "acrobot", "MountainCar-v0": "mountaincar"}
CONFIGS = Path(__file__).resolve().parents[1] / "configs"


class CountingBackend:
    """An evaluation backend that counts every inner-env step it runs (screening and re-checks alike)."""

    def __init__(self, inner: Any) -> None:
        self.inner, self.steps = inner, 0

    def evaluate(self, jobs: Sequence[Any]) -> list[Any]:
        results = self.inner.evaluate(jobs)
        self.steps += sum(int(r.steps) for r in results)
        return results

    def close(self) -> None:
        self.inner.close()


class Rein2Referee(BaseCallback):
    """REIN-2 on the referee's clock: inner-env steps to the first generated agent confirmed a solver.

    Every generated agent is screened by REIN-2 itself on its N episodes (paid for in inner steps);
    one whose screening mean reaches the threshold plays the referee's 100 fresh episodes, like a
    baseline's 10-episode checkpoint hit. Every ``every`` inner steps the referee also scores the
    best screened agent so far on 10 episodes, for the curve. Charged: every inner step the run's
    evaluation backend plays, read from a :class:`CountingBackend` under it: the screening episodes
    (the outer env's ``inner_steps``) and the training loop's re-checks of new bests (the rest).
    """

    def __init__(self, referee: Referee, net: NumpyQNet, budget: int, counter: CountingBackend) -> None:
        super().__init__()
        self.referee, self.net, self.budget, self.counter = referee, net, budget, counter
        self.screen_steps, self.best = 0, -math.inf
        self.best_flat: np.ndarray | None = None
        self.solved, self.charged = False, 0

    @property
    def steps(self) -> int:
        """Every inner step played so far (the recorder's re-checks of this step included)."""
        return self.counter.steps

    def _on_step(self) -> bool:
        try:
            for info in self.locals["infos"]:
                self.screen_steps += int(info["inner_steps"])
                (score,) = info["scores"].values()
                (flat,) = info["generated"].values()
                if score > self.best:
                    self.best, self.best_flat = float(score), np.array(flat, dtype=np.float64)
                if score >= self.referee.threshold:
                    self.referee.confirm(self.steps, self.net.policy(np.asarray(flat, np.float64)), score)
            if self.referee.due(self.steps) and self.best_flat is not None:
                self.referee.check(self.steps, self.net.policy(self.best_flat))
        except Solved:
            self.solved = True
        self.charged = self.steps  # the run's own steps so far (not its final check after the race)
        return not self.solved and self.steps < self.budget


def rein2_config(algo: str, env_id: str) -> Path:
    """The bundled config an ``rein2_*`` algo races with, or a ``--rein2-config`` one."""
    if algo in EXTRA_REIN2:
        return EXTRA_REIN2[algo]
    meta_algo, formulation = REIN2[algo]
    path = CONFIGS / f"{ENV_STEM[env_id]}_{meta_algo}_dqn_{formulation}.yaml"
    if not path.is_file():
        raise SystemExit(f"race: {algo} has no config for {env_id} ({path.relative_to(CONFIGS.parent)})")
    return path


def rein2_run(algo: str, env_id: str, seed: int, budget: int, referee: Referee) -> tuple[int, dict[str, Any]]:
    import tempfile

    import yaml

    from rein2_tiers.config import parse_config
    from rein2_tiers.evaluation import make_backend
    from rein2_tiers.run import train

    path = rein2_config(algo, env_id)
    data = yaml.safe_load(path.read_text())
    leaf_env = data["hierarchy"]["nodes"][1]["env"]  # an id, or {id, kwargs} (e.g. a screening cap)
    if (leaf_env["id"] if isinstance(leaf_env, dict) else leaf_env) != env_id:
        raise SystemExit(f"race: {path} trains on {leaf_env}, not {env_id}")
    data["seed"] = seed
    data["evaluation"]["final_episodes"] = 1  # the referee scores the agents, not the run's final check
    data["train"].update(meta_steps=budget, log_formats=["csv"], progress_bar=False, checkpoint_every=budget)
    assert data["hierarchy"]["nodes"][1]["learner"]["net_arch"] == [], "the race reads a linear Q-net"
    env = gym.make(env_id)
    assert isinstance(env.observation_space, gym.spaces.Box)
    assert isinstance(env.action_space, gym.spaces.Discrete)
    n_in, n_out = int(env.observation_space.shape[0]), int(env.action_space.n)
    env.close()
    net = NumpyQNet([(n_out, n_in), (n_out,)])  # torch's Linear layout: the flat vector REIN-2 writes
    counter = CountingBackend(make_backend(data["evaluation"].get("backend", "vector")))
    callback = Rein2Referee(referee, net, budget, counter)
    try:
        with tempfile.TemporaryDirectory() as out:
            train(parse_config(data), out_dir=out, backend=counter, callbacks={"meta": callback})
    finally:
        counter.close()
    referee.extra["screen_env_steps"] = callback.screen_steps
    referee.extra["recheck_env_steps"] = callback.charged - callback.screen_steps
    shown = path.relative_to(CONFIGS.parent) if path.is_relative_to(CONFIGS.parent) else path
    return callback.charged, {"config": str(shown), "best_screen": callback.best}
