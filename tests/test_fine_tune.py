"""The prepared agent is a starting point: SB3 alone loads it and fine-tunes it with sane settings."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from conftest import tiny_dict

from rein2_tiers.config import parse_config
from rein2_tiers.run import train

# Run in a fresh interpreter: only gymnasium and SB3, as a user without rein2_tiers would.
FINE_TUNE = """
import json, sys
import gymnasium as gym
import numpy as np
from stable_baselines3 import DQN

model = DQN.load(sys.argv[1], env=gym.make("CartPole-v1"))
before = np.concatenate([p.detach().numpy().ravel() for p in model.q_net.parameters()])
settings = {
    "buffer_size": model.buffer_size,
    "replay_capacity": model.replay_buffer.buffer_size,
    "learning_starts": model.learning_starts,
    "eps_start": model.exploration_schedule(1.0),
    "eps_final": model.exploration_final_eps,
}
model.learn(300)
after = np.concatenate([p.detach().numpy().ravel() for p in model.q_net.parameters()])
settings["stored"] = int(model.replay_buffer.size())
settings["moved"] = bool(np.any(before != after))
settings["rein2_tiers_imported"] = any(m.startswith("rein2_tiers") for m in sys.modules)
print(json.dumps(settings))
"""


def test_the_prepared_zip_fine_tunes_with_sb3_alone(tmp_path: Path) -> None:
    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=8)
    data["hierarchy"]["nodes"][1]["learner"]["kwargs"] = {"buffer_size": 5000}  # configured: kept
    result = train(parse_config(data), out_dir=tmp_path)
    out = subprocess.run(
        [sys.executable, "-c", FINE_TUNE, result.leaves["inner"].path],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["buffer_size"] == got["replay_capacity"] == 5000  # the leaf's configured value
    assert got["learning_starts"] == 100  # SB3's default, not the act-only 0
    assert got["eps_start"] == got["eps_final"] == 0.05  # prepared: no random warm-up from 1.0
    assert got["stored"] == 300 and got["moved"]  # it collected and trained
    assert not got["rein2_tiers_imported"]


def test_an_unconfigured_leaf_exports_sb3_defaults(tmp_path: Path) -> None:
    from stable_baselines3 import DQN

    from rein2_tiers.training.export import training_settings

    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=8)
    result = train(parse_config(data), out_dir=tmp_path)
    model = DQN.load(result.leaves["inner"].path)
    assert (model.buffer_size, model.learning_starts) == (1_000_000, 100)  # SB3's defaults
    assert training_settings(model, {"learning_starts": 7})["learning_starts"] == 7
