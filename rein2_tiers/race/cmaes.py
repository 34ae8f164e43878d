"""The CMA-ES contestant: ``cma`` over the very Q-net REIN-2 writes, every candidate episode counted.

``cmaes``: SB3's DQN ``MlpPolicy`` q_net ([64, 64], 4 610 weights on CartPole), separable CMA-ES
(diagonal covariance: full covariance on thousands of dimensions costs far more wall time than
the episodes); ``cmaes_linear``: the linear Q-net (``net_arch: []``) of the linear REIN-2 configs,
full covariance. Both start at SB3's initialisation; every candidate is scored greedily on 10
episodes from the fitness seed range, and every one of those episode steps is the contestant's cost.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3 import DQN

from rein2_tiers.evaluation.greedy import Policy
from rein2_tiers.learners.forward import MLPSpec
from rein2_tiers.learners.sb3 import SB3Learner
from rein2_tiers.race.referee import FITNESS_SEEDS, Referee, Solved
from rein2_tiers.race.task import Task
from rein2_tiers.race.zoo import CMAES, CMAES_LINEAR

SETTINGS = {"cmaes": CMAES, "cmaes_linear": CMAES_LINEAR}


def q_policy(spec: MLPSpec, flat: np.ndarray) -> Policy:
    """The argmax policy of one weight vector of ``spec`` (the package's numpy forward pass)."""
    params = spec.unpack(np.asarray(flat, dtype=np.float32))
    return lambda obs: spec.forward(params, obs)


def cmaes_run(
    task: Task, seed: int, budget: int, referee: Referee, settings: dict[str, Any] = CMAES
) -> tuple[int, dict[str, Any]]:
    """CMA-ES until solved or ``budget`` env steps; the referee checks the distribution's mean."""
    import cma

    kwargs = {"net_arch": settings["net_arch"]}
    model = DQN("MlpPolicy", task.make(), seed=seed, device="cpu", policy_kwargs=kwargs)  # SB3's init
    learner = SB3Learner(model)
    spec = learner.spec
    x0 = learner.get_flat().astype(np.float64)
    options = {**settings["options"], "seed": 1000 + seed, "verbose": -9}
    es = cma.CMAEvolutionStrategy(x0, settings["sigma0"], options)
    fitness_rng = np.random.default_rng([seed, 0])
    steps, generation = 0, 0
    referee.extra = {"n_weights": int(x0.size), "popsize": int(es.popsize), "first_candidate_hit": None}
    try:
        while steps < budget:
            candidates = es.ask()
            fits: list[float] = []
            for x in candidates:
                seeds = fitness_rng.integers(*FITNESS_SEEDS, size=settings["episodes"])
                returns, n = task.play(q_policy(spec, x), seeds)
                steps += n
                fits.append(float(returns.mean()))
                if fits[-1] >= referee.threshold and referee.extra["first_candidate_hit"] is None:
                    referee.extra["first_candidate_hit"] = steps
                if referee.due(steps):
                    referee.check(steps, q_policy(spec, es.mean))
                if steps >= budget:
                    break
            if len(fits) < len(candidates):
                break
            es.tell(candidates, [-f for f in fits])
            generation += 1
    except Solved:
        pass
    referee.extra["generations"] = generation
    hp = {k: settings[k] for k in ("sigma0", "episodes", "options", "net_arch")}
    return steps, {**hp, "popsize": int(es.popsize)}
