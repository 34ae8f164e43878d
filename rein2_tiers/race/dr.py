"""Domain-randomised PPO: SB3 PPO (the zoo settings of the family's base env) on a member mixture.

:func:`train_drppo` trains it on a family's training members (one drawn per episode,
:class:`~rein2_tiers.inner.domain_random.FamilyMixtureEnv`); the race's ``drppo_zero`` and
``drppo_ft`` contestants load such a saved policy (and, where the zoo normalises, its
``VecNormalize`` statistics beside it) from :func:`dr_model_path`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rein2_tiers.errors import Rein2Error
from rein2_tiers.inner.acrobot_family import ACROBOT_FAMILY_ID
from rein2_tiers.inner.family import CARTPOLE_FAMILY_ID
from rein2_tiers.race.task import BASE_ENV, Task
from rein2_tiers.race.zoo import ZOO
from rein2_tiers.transfer.families import bare_id

DR_MODELS = {
    CARTPOLE_FAMILY_ID: Path("benchmarks/results/one_agent/hard"),
    ACROBOT_FAMILY_ID: Path("benchmarks/results/one_agent_acrobot/acrobot"),
}
"""Family env id -> where the DR-PPO agents of the checkout's one-agent benchmark are saved."""


def dr_model_path(task: Task, seed: int, dr_model: Path | None = None) -> Path:
    """``dr_model`` (a zip, or a folder of ``drppo_seed<k>.zip``), else the family's default folder;
    from a folder, training seed ``seed % 3``'s model."""
    folder = dr_model if dr_model is not None else DR_MODELS.get(bare_id(task.env_id))
    if folder is None:
        if task.member or bare_id(task.env_id) in BASE_ENV:
            raise Rein2Error(
                f"no default DR-PPO model for {bare_id(task.env_id)} (defaults: {', '.join(DR_MODELS)}); "
                "give one with --dr-model (rein2_tiers.race.dr.train_drppo trains it)"
            )
        raise Rein2Error(f"drppo contestants race on family members; {task.name!r} is not one")
    path = folder if folder.suffix == ".zip" else folder / f"drppo_seed{seed % 3}.zip"
    if not path.is_file():
        raise Rein2Error(f"no DR-PPO model at {path}; train one first (rein2_tiers.race.dr.train_drppo)")
    return path


def train_drppo(
    members: Sequence[dict[str, Any]], env_id: str, seed: int, steps: int, curve_every: int = 10_000
) -> tuple[Any, dict[str, Any], list[tuple[int, float]]]:
    """DR-PPO on the mixture of ``members`` of family ``env_id``: (model, hyperparameters, curve).

    The model's env is its ``VecNormalize`` (frozen after training) where the zoo normalises.
    """
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from rein2_tiers.inner.domain_random import FamilyMixtureEnv

    hp = ZOO["ppo"][BASE_ENV[env_id]]
    venv = make_vec_env(lambda: FamilyMixtureEnv(list(members), env_id), n_envs=hp["n_envs"], seed=seed)
    norm = hp.get("normalize")
    if norm:
        venv = VecNormalize(venv, gamma=hp["kwargs"].get("gamma", 0.99), **norm)
    model = PPO("MlpPolicy", venv, seed=seed, device="cpu", **hp["kwargs"])
    curve: list[tuple[int, float]] = []

    class Curve(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps % curve_every < hp["n_envs"] and self.model.ep_info_buffer:
                curve.append(
                    (self.num_timesteps, float(np.mean([e["r"] for e in self.model.ep_info_buffer])))
                )
            return True

    model.learn(steps, callback=Curve())
    if isinstance(venv, VecNormalize):
        venv.training = False  # scoring reads observations through the final statistics, frozen
    hp_out = {"n_envs": hp["n_envs"], **hp["kwargs"], "ppo_steps": steps}
    return model, {**hp_out, "normalize": norm} if norm else hp_out, curve
