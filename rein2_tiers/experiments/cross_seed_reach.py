"""Why the paper's formulation does not cross seeds: what the best linear rule reaches on each leaf.

For each leaf seed and subset fraction, the leaf of a two-tier config (a [64, 64] Q-net, offsets on a
random subset drawn from the seed) is written with the offsets that, to first order, best turn its
``Q1 - Q0`` into ``kappa * theta . s`` for a fixed CartPole controller ``theta``: a ridge least-squares
fit of the subset's Jacobian at ``probe_states`` Gaussian states, clipped to the action bound. That is
a rule computed per seed with the whole initial network in hand, more than any seed-general top can
know. Each agent is scored on 100 fresh episodes. If this rule solves few leaves, a generator of
relative offsets on that subset has to search each seed's own network (what REIN-2's meta-learner does
over thousands of meta-steps) rather than map the leaf to its offsets.
The study function ``cross-seed-reach`` (``benchmarks/studies/transfer_cross_seed_reach.yaml``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field

from rein2_tiers.envs.children import LeafChild
from rein2_tiers.evaluation import make_backend
from rein2_tiers.evaluation.greedy import CONFIRM_EPISODES, CONFIRM_SEEDS
from rein2_tiers.transfer.build import score, seed_leaves
from rein2_tiers.transfer.writer import q_values

CONTROLLER = (0.05, 0.2, 1.0, 0.5)
"""theta: push right when theta . (x, x_dot, angle, angle_dot) > 0 (a CartPole-v1 solver)."""
SOLVED = 475.0
"""CartPole-v1's solve threshold (the controller is CartPole's)."""
STATE_SCALE = (0.5, 0.5, 0.05, 0.5)
"""The probe states' std per dimension (about a balancing run's spread)."""


class CrossSeedReachArgs(BaseModel):
    """A two-tier config (paper formulation), the leaf seeds, the subset fractions, the fit's settings."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    config: Path = Path("configs/cartpole_ppo_dqn.yaml")
    seeds: list[int] = Field(default=[0, 1, 2, 10, 11, 12, 13, 14, 15], min_length=1)
    fractions: list[float] = Field(default=[0.01, 0.2], min_length=1)
    kappas: list[float] = Field(default=[0.3, 1.0], min_length=1)
    probe_states: int = Field(default=512, gt=0)
    ridge: float = Field(default=1e-3, gt=0)
    out: Path = Path("rein2_results/cross_seed_reach")


def _q_difference(leaf: LeafChild, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``Q1 - Q0`` at ``states`` for the initial net, and its Jacobian in the subset's weights."""
    idx = torch.as_tensor(leaf.subset.indices)
    flat = torch.tensor(leaf.weights, dtype=torch.float64)
    obs = torch.as_tensor(states)

    def q_diff(sub: torch.Tensor) -> torch.Tensor:
        x = q_values(leaf.spec, flat.index_put((idx,), sub), obs)
        return x[:, 1] - x[:, 0]

    start = flat[idx].clone()
    jac = torch.autograd.functional.jacobian(q_diff, start).numpy()
    return q_diff(start).detach().numpy(), jac


def fitted_agent(
    leaf: LeafChild, fit: tuple[np.ndarray, np.ndarray], states: np.ndarray, kappa: float, ridge: float
) -> np.ndarray:
    """The leaf's weights with the clipped least-squares offsets toward ``kappa * theta . s``.

    ``fit``: ``_q_difference(leaf, states)``, computed once per leaf for every ``kappa``.
    """
    q0, jac = fit
    target = kappa * states @ np.array(CONTROLLER) - q0
    offsets = np.linalg.solve(jac.T @ jac + ridge * np.eye(jac.shape[1]), jac.T @ target)
    bound = leaf.subset.bound * leaf.subset.max_scale
    return leaf.agent(leaf.subset.initial + np.clip(offsets, -bound, bound).astype(np.float32))


def run_cross_seed_reach(args: CrossSeedReachArgs) -> None:
    """One JSON per fraction under ``out``: each kappa's 100-episode score per leaf seed."""
    torch.set_num_threads(1)
    states = np.random.default_rng(0).standard_normal((args.probe_states, 4)) * np.array(STATE_SCALE)
    backend = make_backend("vector")
    args.out.mkdir(parents=True, exist_ok=True)
    for fraction in args.fractions:
        path = args.out / f"fraction{fraction:g}.json"
        if path.exists():
            print(path.read_text())
            continue
        leaves = seed_leaves(args.config, args.seeds, backend, fraction)
        scores: dict[str, dict[str, float]] = {f"{kappa:g}": {} for kappa in args.kappas}
        for seed, leaf in zip(args.seeds, leaves, strict=True):
            fit = _q_difference(leaf, states)
            episodes = np.random.default_rng([seed, 0xC5]).integers(*CONFIRM_SEEDS, CONFIRM_EPISODES)
            for kappa in args.kappas:
                weights = fitted_agent(leaf, fit, states, kappa, args.ridge)
                scores[f"{kappa:g}"][str(seed)] = score(backend, leaf, weights, episodes)[0]
        result = {
            "config": str(args.config),
            "fraction": fraction,
            "subset_size": leaves[0].subset.size,
            "scores": scores,
            "solved": {k: sum(v >= SOLVED for v in r.values()) for k, r in scores.items()},
        }
        path.write_text(json.dumps(result, indent=1))
        print(json.dumps(result))
    backend.close()
