"""``outer.scale_by_obs_bounds``: first-layer weights scaled by their input's observation bounds."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from conftest import CONFIGS, meta_rows, tiny_dict
from stable_baselines3 import DQN

from rein2_tiers.config import parse_config
from rein2_tiers.errors import ConfigError
from rein2_tiers.run import train
from rein2_tiers.strategies import input_scales
from rein2_tiers.wiring import build_system, make_outer_env


def _linear_full(env: str, **outer: object) -> dict:
    data = tiny_dict(env)
    data["hierarchy"]["nodes"][0]["outer"].update(action_scale=2.0, **outer)
    data["hierarchy"]["nodes"][1]["learner"]["net_arch"] = []
    data["hierarchy"]["edges"][0]["strategy"] = {"name": "full"}
    return data


def test_input_scales_follow_torch_layout() -> None:
    """Weight j of a torch Linear(in, out), flattened, reads input j % in."""
    layer = torch.nn.Linear(2, 3)
    flat = torch.nn.utils.parameters_to_vector(layer.parameters()).detach().numpy()
    indices = np.arange(flat.size)
    scales = input_scales(indices, (2, 3), np.array([-1.2, -0.07]), np.array([0.6, 0.07]), 2.0)
    weight_scales = scales[:6].reshape(3, 2)  # torch's (out, in)
    np.testing.assert_allclose(weight_scales[:, 0], 2.0 / 0.9, rtol=1e-6)
    np.testing.assert_allclose(weight_scales[:, 1], 2.0 / 0.07, rtol=1e-6)
    np.testing.assert_array_equal(scales[6:], np.float32(2.0))  # biases keep the scale


def test_unbounded_inputs_keep_the_scale() -> None:
    low, high = np.array([-4.8, -np.inf, -0.42, -np.inf]), np.array([4.8, np.inf, 0.42, np.inf])
    scales = input_scales(np.arange(8), (4, 2), low, high, 1.0)
    np.testing.assert_allclose(scales, [1 / 4.8, 1, 1 / 0.42, 1] * 2, rtol=1e-6)


def test_generated_weights_act_as_on_rescaled_observations() -> None:
    """The same action gives velocity weights 1/0.07 times as large on MountainCar; output unchanged."""
    plain = make_outer_env(parse_config(_linear_full("MountainCar-v0")))
    scaled = make_outer_env(parse_config(_linear_full("MountainCar-v0", scale_by_obs_bounds=True)))
    action = np.resize([0.5, -0.75, 0.9], plain.action_space.shape[0]).astype(np.float32)
    (child_plain,), (child_scaled,) = plain.children, scaled.children
    w_plain, w_scaled = child_plain.subset.values(action), child_scaled.subset.values(action)
    init = child_plain.subset.initial
    np.testing.assert_array_equal(child_scaled.subset.initial, init)
    ratio = (w_scaled - init)[:6].reshape(3, 2) / (w_plain - init)[:6].reshape(3, 2)
    np.testing.assert_allclose(ratio[:, 0], 1 / 0.9, rtol=1e-4)
    np.testing.assert_allclose(ratio[:, 1], 1 / 0.07, rtol=1e-4)
    np.testing.assert_array_equal(w_scaled[6:], w_plain[6:])
    assert scaled.observation_space.contains(scaled.reset(seed=0)[0])
    _, reward, *_ = scaled.step(action)
    assert np.isfinite(reward)


def test_default_is_unchanged_and_bounds_match_the_difference_observation() -> None:
    cfg = parse_config(_linear_full("MountainCar-v0", scale_by_obs_bounds=True, observation="difference"))
    env = make_outer_env(cfg)
    env.reset(seed=0)
    for a in (np.ones, lambda s: -np.ones(s)):
        obs, *_ = env.step(a(env.action_space.shape[0]).astype(np.float32))
        assert env.observation_space.contains(obs)
    assert make_outer_env(parse_config(_linear_full("MountainCar-v0"))).children[0].subset.scale == 2.0


def test_meta_children_are_refused() -> None:
    data = tiny_dict()
    nodes = data["hierarchy"]["nodes"]
    nodes.insert(0, {"id": "top", "learner": nodes[0]["learner"], "outer": {"scale_by_obs_bounds": True}})
    data["hierarchy"]["edges"].append(
        {"parent": "top", "child": "meta", "strategy": {"name": "random", "size": 4}}
    )
    with pytest.raises(ConfigError, match=r"scale_by_obs_bounds.*meta-learner"):
        build_system(parse_config(data))


def _short_run(tmp_path, bounds: bool):
    data = yaml.safe_load((CONFIGS / "mountaincar_ppo_dqn_linear_best.yaml").read_text())
    data["hierarchy"]["nodes"][0]["outer"]["scale_by_obs_bounds"] = bounds
    data["evaluation"].update(final_episodes=10)
    data["train"] = {
        "meta_steps": 200,
        "log_formats": ["csv"],
        "progress_bar": False,
        "checkpoint_every": 200,
    }
    result = train(parse_config(data), out_dir=tmp_path / str(bounds))
    return result, [float(r["inner/score"]) for r in meta_rows(result.run_dir)]


def test_mountaincar_linear_agents_reach_the_flag_with_bounds(tmp_path) -> None:
    """The option's reason to exist: MountainCar's raw velocity is too small for unscaled weights.

    Seed 0, 200 meta-steps (measured): with the bounds 12 % of the generated agents reach the flag
    at least once in their 10 episodes, without them 1 agent in 200 (0.5 %).
    """
    with_bounds, scores = _short_run(tmp_path, True)
    _, plain_scores = _short_run(tmp_path, False)
    reached, plain_reached = np.mean(np.array(scores) > -200), np.mean(np.array(plain_scores) > -200)
    assert reached >= 0.08 and plain_reached <= 0.02, (reached, plain_reached)
    # The export is a plain SB3 DQN on the raw env: the scaling lives in its weights.
    model = DQN.load(with_bounds.leaves["inner"].path)
    env = gym.make("MountainCar-v0")
    reached = []
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        terminated = truncated = False
        while not (terminated or truncated):
            obs, _, terminated, truncated, _ = env.step(int(model.predict(obs, deterministic=True)[0]))
        reached.append(terminated)
    assert any(reached), "the exported agent never reaches the flag"
