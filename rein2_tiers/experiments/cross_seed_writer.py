"""A top trained on leaves of some seeds that generates solvers for leaves of seeds it never saw.

The top is a REIN-2 meta-learner (the config's SB3 PPO) whose action is a behaviour, a linear rule
``theta . s + bias > 0`` for pushing right, in per-std units of the writer's probe states. Each
meta-step writes that behaviour into a leaf of one training seed through the behaviour writer
(:mod:`rein2_tiers.transfer.writer`: it reads the leaf's initialised network and fits relative
offsets on the leaf's own random subset), scores the written leaf on ``episodes`` greedy episodes,
and gets their mean return as reward. After training, its deterministic behaviour is written into
the leaves of the test seeds, each scored on 100 fresh episodes. Each test seed's offsets are also
written into the next test seed's leaf (the transplant): how much of the agent is that seed's own.
The study function ``cross-seed-writer`` (``benchmarks/studies/transfer_cross_seed_writer.yaml``).
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field

from rein2_tiers.config import load_config
from rein2_tiers.envs.children import LeafChild
from rein2_tiers.evaluation import make_backend
from rein2_tiers.evaluation.base import Backend
from rein2_tiers.evaluation.greedy import CONFIRM_EPISODES, CONFIRM_SEEDS
from rein2_tiers.experiments.one_step import NOTHING, OneStepEnv
from rein2_tiers.learners.sb3 import build_model
from rein2_tiers.transfer.build import score, seed_leaves
from rein2_tiers.transfer.writer import WriterSettings, write_behaviour, written_agent

SOLVED = 475.0
"""CartPole-v1's solve threshold."""
PERFECT = 500.0
"""CartPole-v1's most: every one of the 100 episodes balanced to the time limit."""


class CrossSeedWriterArgs(BaseModel):
    """The two-tier config (its meta-learner and its leaf), the seeds, the top's budget, the writer."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    config: Path = Path("configs/cartpole_ppo_dqn.yaml")
    fraction: float | None = Field(default=None, gt=0, le=1)
    """Overrides the edge's subset fraction (the paper's: 0.01)."""
    train_seeds: list[int] = Field(default=[0, 1, 2], min_length=1)
    test_seeds: list[int] = Field(default=list(range(800, 818)), min_length=2)
    meta_steps: int = Field(default=256, ge=0, le=100_000)
    episodes: int = Field(default=3, gt=0, le=100)
    """Greedy episodes per written training leaf (the meta-learner's reward is their mean)."""
    top_seed: int = 0
    behaviour: list[float] | None = None
    """A fixed behaviour (gains per state std, then the bias) instead of a trained top: a control."""
    writer: WriterSettings = WriterSettings()
    variant: str = Field(default="writer", pattern=r"^[\w.-]+$")
    """The result's file name under ``out``: ``<variant>.json``."""
    out: Path = Path("rein2_results/cross_seed_writer")


class BehaviourEnv(OneStepEnv):
    """One-step episodes: the action is a behaviour, written into the next training leaf and scored."""

    def __init__(self, leaves: list[LeafChild], backend: Backend, args: CrossSeedWriterArgs) -> None:
        self.leaves, self.backend, self.args = leaves, backend, args
        n_in = leaves[0].spec.layers[0][0]
        self.action_space = gym.spaces.Box(-1.0, 1.0, (n_in + 1,), np.float32)
        self.writes = 0
        self.inner_steps = 0
        self.episode_rng = np.random.default_rng([args.top_seed, 0xB7])

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        leaf = self.leaves[self.writes % len(self.leaves)]
        self.writes += 1
        theta, bias = behaviour_of(action, self.args.writer)
        offsets = write_behaviour(leaf, theta, bias, self.args.writer)
        seeds = self.episode_rng.integers(0, 2**31 - 1, self.args.episodes)
        mean, steps = score(self.backend, leaf, written_agent(leaf, offsets), seeds)
        self.inner_steps += steps
        return NOTHING.copy(), float(mean), True, False, {"inner_steps": steps}


def behaviour_of(action: np.ndarray, writer: WriterSettings) -> tuple[list[float], float]:
    """The rule's gains (the action's first entries over the probe states' std) and bias."""
    a = np.clip(np.asarray(action, np.float64), -1.0, 1.0)
    return list(a[:-1] / np.asarray(writer.state_scale)), float(a[-1])


def _trained_behaviour(args: CrossSeedWriterArgs, backend: Backend) -> tuple[np.ndarray, int]:
    """The top's deterministic behaviour after ``meta_steps`` and the inner steps its training cost."""
    env = BehaviourEnv(seed_leaves(args.config, args.train_seeds, backend, args.fraction), backend, args)
    meta = next(n for n in load_config(args.config).hierarchy.nodes if n.env is None)
    model = build_model(meta.learner, env, args.top_seed, path="cross-seed-writer")
    if args.meta_steps:
        model.learn(args.meta_steps)
    action, _ = model.predict(NOTHING, deterministic=True)
    return np.asarray(action, np.float64), env.inner_steps


def run_cross_seed_writer(args: CrossSeedWriterArgs) -> None:
    """``<variant>.json`` under ``out``: the behaviour, its training cost, each test seed's scores."""
    torch.set_num_threads(1)
    path = args.out / f"{args.variant}.json"
    if path.exists():
        print(path.read_text())
        return
    backend = make_backend("vector")
    if args.behaviour is not None:
        action, train_steps = np.asarray(args.behaviour, np.float64), 0
    else:
        action, train_steps = _trained_behaviour(args, backend)
    theta, bias = behaviour_of(action, args.writer)
    leaves = seed_leaves(args.config, args.test_seeds, backend, args.fraction)
    offsets = [write_behaviour(leaf, theta, bias, args.writer) for leaf in leaves]
    rows = []
    for i, (seed, leaf) in enumerate(zip(args.test_seeds, leaves, strict=True)):
        episodes = np.random.default_rng([seed, 0xC5]).integers(*CONFIRM_SEEDS, CONFIRM_EPISODES)
        mine = score(backend, leaf, written_agent(leaf, offsets[i]), episodes)[0]
        donor = (i - 1) % len(leaves)  # the previous test seed's offsets, on this seed's subset
        transplant = score(backend, leaf, written_agent(leaf, offsets[donor]), episodes)[0]
        rows.append(
            {"seed": seed, "score": mine, "transplant_from": args.test_seeds[donor], "transplant": transplant}
        )
    backend.close()
    full = np.stack([written_agent(leaf, o) - leaf.weights for leaf, o in zip(leaves, offsets, strict=True)])
    distance = np.linalg.norm(full[:, None] - full[None], axis=-1)[np.triu_indices(len(leaves), 1)]
    result = {
        "config": str(args.config),
        "variant": args.variant,
        "fraction": args.fraction,
        "top_seed": args.top_seed,
        "subset_size": int(leaves[0].subset.size),
        "train_seeds": args.train_seeds,
        "meta_steps": args.meta_steps,
        "train_inner_steps": train_steps,
        "behaviour": [round(float(x), 6) for x in action],
        "rows": rows,
        "solved": sum(r["score"] >= SOLVED for r in rows),
        "perfect": sum(r["score"] >= PERFECT for r in rows),
        "transplant_solved": sum(r["transplant"] >= SOLVED for r in rows),
        "offset_norm": [round(float(np.linalg.norm(f)), 4) for f in full],
        "pairwise_offset_distance": {"min": float(distance.min()), "median": float(np.median(distance))},
    }
    args.out.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=1))
    print(
        json.dumps(
            {
                k: result[k]
                for k in ("solved", "perfect", "transplant_solved", "train_inner_steps", "behaviour")
            }
        )
    )
