"""The Acrobot family's reference controller: every member solvable, one agent not enough.

    python benchmarks/acrobot_controller.py            # the members table (family: docs/record/transfer.md)
    python benchmarks/acrobot_controller.py --fit      # refit the controller (how BASE was found)

``BASE`` is a linear swing-up controller for Acrobot-v1: torque +1 (action 2) when
``w . obs + b > 0``, else -1 (action 0). On a member it is used with its weights times the
member's :func:`~rein2_tiers.inner.acrobot_family.acrobot_effective_signs` ("own"), and
unchanged ("default": the default member's solver). The table gives both, as the mean return over
100 episodes (seeds 0-99, the numpy batch, bit-identical to gymnasium); ``tests/test_acrobot_family.py``
asserts the same claims.

``--fit``: CMA-ES (``cma``, popsize 10, sigma0 0.5, seed 1, 25 generations) over ``(w, b)`` from
``w = dtheta1 * 0.1 + dtheta2``, fitness = the mean over Acrobot-v1 and three heavier variants
(``link_mass_2`` 1.25, ``link_moi`` 1.25, ``link_length_1`` 1.15) of 20 episodes each (fresh seeds
per generation from ``default_rng(0)``); ``BASE`` is its final mean
``(1.176, 0.989, -1.15, -1.274, -1.006, 2.799, 0.117)`` rounded to two decimals (-1.006 to -1.0).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from rein2_tiers.inner.acrobot_family import (
    acrobot_effective_signs,
    acrobot_heldout_members,
    acrobot_training_members,
)
from rein2_tiers.inner.batch import AcrobotFamilyEpisodeBatch

BASE = (1.18, 0.99, -1.15, -1.27, -1.0, 2.8, 0.12)  # w (cos1, sin1, cos2, sin2, dtheta1, dtheta2), b
Act = Callable[[np.ndarray], np.ndarray]


def controller(x: Sequence[float] | np.ndarray = BASE, signs: Sequence[int] = (1,) * 6) -> Act:
    """The threshold policy of ``x = (w, b)`` with ``w`` times ``signs``."""
    w = np.asarray(x[:6], dtype=np.float64) * np.asarray(signs, dtype=np.float64)
    b = float(x[6])
    return lambda obs: np.where(obs.astype(np.float64) @ w + b > 0, 2, 0)


def mean_return(kwargs: dict[str, Any], act: Act, episodes: int = 100, first_seed: int = 0) -> float:
    """Mean return of ``episodes`` episodes with seeds ``first_seed, first_seed + 1, ...``."""
    batch = AcrobotFamilyEpisodeBatch(episodes, **kwargs)
    obs, total = batch.reset(list(range(first_seed, first_seed + episodes))), 0.0
    while batch.active.size:
        obs, rewards, _ = batch.step(act(obs))
        total += float(rewards.sum())
    return total / episodes


def fit() -> np.ndarray:
    import cma

    variants = [{}, {"link_mass_2": 1.25}, {"link_moi": 1.25}, {"link_length_1": 1.15}]
    es = cma.CMAEvolutionStrategy([0, 0, 0, 0, 0.1, 1, 0], 0.5, {"seed": 1, "verbose": -9, "popsize": 10})
    rng = np.random.default_rng(0)
    for generation in range(25):
        xs = es.ask()
        first = int(rng.integers(1000, 10**6))
        fits = [np.mean([mean_return(kw, controller(x), 20, first) for kw in variants]) for x in xs]
        es.tell(xs, [-f for f in fits])
        print(
            f"generation {generation}: best {max(fits):.1f}, mean {np.round(es.mean, 2).tolist()}", flush=True
        )
    return np.asarray(es.mean)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fit", action="store_true", help="refit the controller with CMA-ES first")
    args = parser.parse_args(argv)
    base = np.round(fit(), 2) if args.fit else np.asarray(BASE)
    print("| split | member | kwargs | effective signs | own | default |")
    print("|---|---|---|---|---|---|")
    for split, members in (("train", acrobot_training_members()), ("held-out", acrobot_heldout_members())):
        for name, kw in members.items():
            signs = acrobot_effective_signs(kw)
            own = mean_return(kw, controller(base, signs))
            default = mean_return(kw, controller(base))
            text = ", ".join(f"{k} {v}" for k, v in kw.items()) or "{}"
            sign_text = "".join("+" if s > 0 else "-" for s in signs)
            print(f"| {split} | {name} | {text} | {sign_text} | {own:.1f} | {default:.1f} |", flush=True)


if __name__ == "__main__":
    main()
