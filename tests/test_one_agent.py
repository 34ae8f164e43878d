"""Single-agent peers of a factory: the domain-randomised env and benchmarks/one_agent.py, tiny budgets."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from conftest import bench_script

from rein2_tiers.evaluation.greedy import play
from rein2_tiers.inner.acrobot_family import ACROBOT_FAMILY_ID, acrobot_training_members
from rein2_tiers.inner.domain_random import FamilyMixtureEnv
from rein2_tiers.inner.family import CARTPOLE_FAMILY_ID, hard_heldout_members, hard_training_members

pytest.importorskip("cma")


def _one_agent():
    from rein2_tiers.experiments import one_agent

    return one_agent


def test_mixture_draws_members_per_episode_reproducibly() -> None:
    members = [{}, {"force_sign": -1}, {"obs_signs": [1, 1, -1, 1], "length": 0.3}]
    env, twin = FamilyMixtureEnv(members), FamilyMixtureEnv(members)
    drawn, rng = [], np.random.default_rng(0)
    for episode in range(30):
        seed = 5 if episode == 0 else None
        (obs, info), (obs2, info2) = env.reset(seed=seed), twin.reset(seed=seed)
        assert info == info2 and obs.tobytes() == obs2.tobytes()
        drawn.append(info["member"])
        done = False
        while not done:
            action = int(rng.integers(2))
            obs, _, terminated, truncated, info = env.step(action)
            obs2, *_ = twin.step(action)
            assert obs.tobytes() == obs2.tobytes() and info["member"] == drawn[-1]
            done = terminated or truncated
    assert set(drawn) == {0, 1, 2}
    with pytest.raises(ValueError, match="at least one member"):
        FamilyMixtureEnv([])


def test_member_episodes_match_gymnasium() -> None:
    kwargs = hard_heldout_members()["reversed-angle-long"]
    w = np.array([[0.1, -0.3, 2.0, -0.5], [-0.2, 0.4, -1.5, 0.6]])
    act = lambda obs: np.argmax(obs.astype(np.float64) @ w.T, axis=1)  # noqa: E731
    returns, steps = play(act, CARTPOLE_FAMILY_ID, kwargs, [3, 4, 5])
    want = []
    for seed in (3, 4, 5):
        env = gym.make(CARTPOLE_FAMILY_ID, **kwargs)
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, r, terminated, truncated, _ = env.step(int(act(obs[None])[0]))
            total, done = total + float(r), terminated or truncated
        want.append(total)
    assert returns.tolist() == want and steps == sum(want) and len(set(want)) > 1


def test_one_agent_writes_scores_that_its_weights_reproduce(tmp_path: Path) -> None:
    one_agent, script = _one_agent(), bench_script("one_agent")
    argv = ["--family", "hard", "--seeds", "0", "--ppo-steps", "512", "--generations", "1"]
    argv += ["--fitness-episodes", "1", "--score-episodes", "3", "--out", str(tmp_path)]
    script.main(argv)
    for method in ("drppo", "cmaes_linear"):
        r = json.loads((tmp_path / "hard" / f"{method}_seed0.json").read_text())
        assert set(r["scores"]["train"]) == set(hard_training_members())
        assert set(r["scores"]["heldout"]) == set(hard_heldout_members())
        assert all(1 <= s <= 500 for split in r["scores"].values() for s in split.values())
        assert r["solved"]["heldout"] == sorted(n for n, s in r["scores"]["heldout"].items() if s >= 475)
    assert (tmp_path / "hard" / "drppo_seed0.zip").is_file()
    r = json.loads((tmp_path / "hard" / "cmaes_linear_seed0.json").read_text())
    assert r["env_steps_used"] > 0 and len(r["weights"]) == 10
    # The committed weights reproduce the committed scores (same fresh-seed stream).
    act = one_agent.linear_act(np.array(r["weights"]))
    rescored = one_agent.score_members(act, hard_training_members(), np.random.default_rng([0, 3]), 3)
    np.testing.assert_allclose(list(rescored.values()), list(r["scores"]["train"].values()), atol=0.5)
    assert "| drppo | 0 |" in (tmp_path / "report.md").read_text()
    script.main(argv)  # finished runs are skipped: the JSON stays as it was
    assert json.loads((tmp_path / "hard" / "cmaes_linear_seed0.json").read_text()) == r


def test_population_episodes_match_one_run_per_candidate_on_acrobot() -> None:
    """CMA-ES's batched fitness (every candidate's episodes in one batch) returns what one
    ``play`` per candidate returns; the family's mixture env draws Acrobot members."""
    one_agent = _one_agent()
    train = one_agent.family_members("acrobot")["train"]
    assert set(train) == set(acrobot_training_members())
    kwargs = {**train["acro-reversed"], "max_episode_steps": 60}  # capped for time
    rng = np.random.default_rng(0)
    candidates = [rng.normal(size=21) for _ in range(3)]
    seeds = rng.integers(0, 10**6, size=(3, 2))
    got, steps = one_agent.PopulationEpisodes(kwargs, ACROBOT_FAMILY_ID, (3, 6)).run(candidates, seeds)
    want = [
        play(one_agent.linear_act(x, (3, 6)), ACROBOT_FAMILY_ID, kwargs, s)
        for x, s in zip(candidates, seeds, strict=True)
    ]
    assert got.tolist() == [w[0].tolist() for w in want] and steps == sum(w[1] for w in want)
    env = FamilyMixtureEnv(list(train.values())[:3], ACROBOT_FAMILY_ID)
    assert env.observation_space.shape == (6,) and env.reset(seed=1)[1]["member"] in (0, 1, 2)
