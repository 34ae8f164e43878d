"""Is one agent enough for a task family? The best single policies, scored on every member.

Two single-agent peers of a factory, both trained on the family's TRAINING members only:

* ``drppo``: domain-randomised SB3 PPO (:func:`rein2_tiers.race.dr.train_drppo`: ``MlpPolicy``, the
  RL Zoo settings of the family's base env, CartPole-v1's or Acrobot-v1's with its ``VecNormalize``)
  on a training member drawn per episode; ``ppo_steps`` env steps.
* ``cmaes_linear``: CMA-ES (``cma``) over one linear Q-net (``net_arch: []``, argmax; 10 weights on
  CartPole, 21 on Acrobot; from SB3's initialisation, sigma0 0.5 as the race's ``cmaes_linear``),
  fitness = the mean over the training members of the mean return of ``fitness_episodes`` fresh
  episodes each; ``generations`` generations; the final policy is the distribution's mean.

Then the policy plays 100 fresh episodes (seeds disjoint from every training and fitness seed) on
EVERY member, training and held-out; a member is solved at a 100-episode mean >= the base env's
threshold (475; Acrobot -100). Families: ``hard`` (sign transforms), ``easy`` (the physics-only
``cartpole_variants``, with two unseen variants as held-out) and ``acrobot``.

Output under ``out/<family>/``: ``<method>_seed<seed>.json`` (per-member scores, steps used, wall
seconds, hyperparameters, the training curve) and, for ``drppo``, ``drppo_seed<seed>.zip`` (the
trained policy: the race's ``drppo_zero`` / ``drppo_ft`` load it; on Acrobot also
``drppo_seed<seed>.vecnormalize.pkl``, its frozen observation statistics). ``out/report.md`` is
rebuilt from all JSON files. A finished (family, method, seed) is skipped on rerun.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field

from rein2_tiers.errors import Rein2Error
from rein2_tiers.evaluation.greedy import play
from rein2_tiers.inner.acrobot_family import (
    ACROBOT_FAMILY_ID,
    acrobot_heldout_members,
    acrobot_training_members,
)
from rein2_tiers.inner.batch import make_episode_batch
from rein2_tiers.inner.family import (
    CARTPOLE_FAMILY_ID,
    cartpole_variants,
    hard_heldout_members,
    hard_training_members,
)
from rein2_tiers.race.dr import train_drppo
from rein2_tiers.race.referee import FITNESS_SEEDS
from rein2_tiers.race.sb3 import greedy
from rein2_tiers.race.zoo import CMAES_LINEAR
from rein2_tiers.transfer.families import solve_threshold

FAMILIES: dict[str, dict[str, Any]] = {  # env id (its spec's reward_threshold solves), linear Q-net shape
    "hard": {"env_id": CARTPOLE_FAMILY_ID, "shape": (2, 4)},
    "easy": {"env_id": CARTPOLE_FAMILY_ID, "shape": (2, 4)},
    "acrobot": {"env_id": ACROBOT_FAMILY_ID, "shape": (3, 6)},
}
SCORE_EPISODES = 100
SCORE_SEEDS = (2**31 - 2**28, 2**31 - 1)  # inside the confirmation range; drawn with rng [seed, 3]
METHODS = ["drppo", "cmaes_linear"]
EASY_HELDOUT = {  # two unseen physics variants
    "long-heavy-cart": {"length": 0.6, "masscart": 1.5},
    "high-gravity-weak": {"gravity": 11.5, "force_mag": 8.0},
}
Act = Callable[[np.ndarray], np.ndarray]


def family_members(family: str) -> dict[str, dict[str, dict[str, Any]]]:
    """``{"train": {name: kwargs}, "heldout": {...}}`` of ``family`` (``hard``, ``easy``, ``acrobot``)."""
    if family == "hard":
        return {"train": hard_training_members(), "heldout": hard_heldout_members()}
    if family == "easy":
        return {"train": cartpole_variants(), "heldout": {k: dict(v) for k, v in EASY_HELDOUT.items()}}
    if family == "acrobot":
        return {"train": acrobot_training_members(), "heldout": acrobot_heldout_members()}
    raise Rein2Error(f"one-agent: unknown family {family!r}; known: {', '.join(FAMILIES)}")


def score_members(
    act: Act,
    members: dict[str, dict[str, Any]],
    rng: np.random.Generator,
    episodes: int = SCORE_EPISODES,
    env_id: str = CARTPOLE_FAMILY_ID,
) -> dict[str, float]:
    """``episodes`` fresh episodes per member: name -> mean return."""
    out = {}
    for name, kwargs in members.items():
        seeds = rng.integers(*SCORE_SEEDS, size=episodes)
        out[name] = round(float(play(act, env_id, kwargs, seeds)[0].mean()), 2)
    return out


def linear_act(flat: np.ndarray, shape: tuple[int, int] = (2, 4)) -> Act:
    """The argmax policy of a linear Q-net (torch Linear layout: weight ``shape`` (actions, obs),
    then bias (actions,)), in float64 as the committed results were scored."""
    flat = np.asarray(flat, dtype=np.float64)
    w, b = flat[: shape[0] * shape[1]].reshape(shape), flat[shape[0] * shape[1] :]
    return lambda obs: (np.asarray(obs, dtype=np.float64) @ w.T + b).argmax(axis=1)


class PopulationEpisodes:
    """Every candidate's fitness episodes on one member in ONE numpy batch (episode ``i`` belongs to
    candidate ``i // episodes``), each candidate's actions computed as :func:`linear_act` computes
    them: the same returns as one ``play`` per candidate, at a fraction of the
    per-step cost (a batch step costs about the same for 5 episodes as for 65)."""

    def __init__(self, kwargs: dict[str, Any], env_id: str, shape: tuple[int, int]) -> None:
        self.kwargs, self.env_id, self.shape = dict(kwargs), env_id, shape

    def run(self, candidates: Sequence[np.ndarray], seeds: np.ndarray) -> tuple[np.ndarray, int]:
        """``seeds`` (candidates, episodes) -> returns of the same shape, and the env steps."""
        acts = [linear_act(x, self.shape) for x in candidates]
        owner = np.arange(seeds.size) // seeds.shape[1]
        batch = make_episode_batch(self.env_id, self.kwargs, seeds.size)
        obs = batch.reset([int(s) for s in seeds.ravel()])
        returns = np.zeros(seeds.size)
        steps = 0
        while batch.active.size:
            idx = batch.active
            owners = owner[idx]
            actions = np.empty(len(idx), dtype=np.int64)
            for c in np.unique(owners):
                rows = owners == c
                actions[rows] = acts[c](obs[rows])
            obs, rewards, _ = batch.step(actions)
            returns[idx] += rewards
            steps += len(idx)
        return returns.reshape(seeds.shape), steps


def cmaes_family(
    members: list[dict[str, Any]], seed: int, generations: int, episodes: int, family: str = "hard"
) -> tuple[np.ndarray, dict[str, Any], list[tuple[int, float]], int]:
    """CMA-ES over one linear Q-net on the members' mean score; returns the mean policy's weights."""
    import cma
    from stable_baselines3 import DQN

    from rein2_tiers.inner.domain_random import FamilyMixtureEnv

    spec = FAMILIES[family]
    init = DQN(
        "MlpPolicy",
        FamilyMixtureEnv(members[:1], spec["env_id"]),
        seed=seed,
        device="cpu",
        policy_kwargs={"net_arch": []},
    )
    x0 = np.concatenate([p.detach().numpy().astype(np.float64).ravel() for p in init.q_net.parameters()])
    settings = CMAES_LINEAR
    es = cma.CMAEvolutionStrategy(
        x0, settings["sigma0"], {**settings["options"], "seed": 1000 + seed, "verbose": -9}
    )
    rng = np.random.default_rng([seed, 0])
    runners = [PopulationEpisodes(kw, spec["env_id"], spec["shape"]) for kw in members]
    curve: list[tuple[int, float]] = []
    steps = 0
    for _ in range(generations):
        candidates = es.ask()
        # Drawn candidate by candidate, member by member, `episodes` at a time: the draws (and so the
        # returns) of one episode run per candidate and member, as this benchmark first ran.
        seeds = np.array([[rng.integers(*FITNESS_SEEDS, size=episodes) for _ in runners] for _ in candidates])
        means = np.empty((len(candidates), len(runners)))
        for m, runner in enumerate(runners):
            returns, n = runner.run(candidates, seeds[:, m])
            steps += n
            means[:, m] = returns.mean(axis=1)
        fits = [float(np.mean(row)) for row in means]
        es.tell(candidates, [-f for f in fits])
        curve.append((steps, max(fits)))
    hp = {
        "sigma0": settings["sigma0"],
        "popsize": int(es.popsize),
        "generations": generations,
        "episodes": episodes,
    }
    return np.asarray(es.mean), hp, curve, steps


class OneAgentArgs(BaseModel):
    """Families x methods x seeds, the training budgets, the scoring episodes, the results folder."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    family: list[Literal["hard", "easy", "acrobot"]] = ["hard"]
    methods: list[Literal["drppo", "cmaes_linear"]] = ["drppo", "cmaes_linear"]
    seeds: list[int] = Field(default=[0, 1, 2], min_length=1)
    ppo_steps: int = Field(default=300_000, gt=0, description="drppo: env steps of training")
    generations: int = Field(default=100, gt=0, description="cmaes_linear: CMA-ES generations")
    fitness_episodes: int = Field(default=5, gt=0, description="cmaes_linear: episodes per member")
    score_episodes: int = Field(default=SCORE_EPISODES, gt=0, description="fresh episodes per member")
    out: Path = Path("benchmarks/results/one_agent")


def run_one(family: str, method: str, seed: int, args: OneAgentArgs, out: Path) -> dict[str, Any]:
    torch.set_num_threads(1)
    members, spec = family_members(family), FAMILIES[family]
    train = list(members["train"].values())
    start = time.perf_counter()
    path = out / family / f"{method}_seed{seed}"
    path.parent.mkdir(parents=True, exist_ok=True)
    if method == "drppo":
        model, hp, curve = train_drppo(train, spec["env_id"], seed, args.ppo_steps)
        model.save(path.with_suffix(".zip"))
        normalizer = model.get_env() if "normalize" in hp else None
        if normalizer is not None:
            normalizer.save(str(path.with_suffix(".vecnormalize.pkl")))
        act, used = greedy(model, normalizer), int(model.num_timesteps)
        extra: dict[str, Any] = {}
    else:
        flat, hp, curve, used = cmaes_family(train, seed, args.generations, args.fitness_episodes, family)
        act, extra = linear_act(flat, spec["shape"]), {"weights": [round(float(v), 5) for v in flat]}
    rng = np.random.default_rng([seed, 3])
    scores = {
        split: score_members(act, kw, rng, args.score_episodes, spec["env_id"])
        for split, kw in members.items()
    }
    threshold = solve_threshold(spec["env_id"])
    result = {
        "family": family,
        "method": method,
        "seed": seed,
        "env_id": spec["env_id"],
        "env_steps_used": used,
        "threshold": threshold,
        "score_episodes": args.score_episodes,
        "scores": scores,
        "solved": {split: sorted(n for n, s in sc.items() if s >= threshold) for split, sc in scores.items()},
        "wall_seconds": round(time.perf_counter() - start, 1),
        "hyperparameters": hp,
        "curve": curve,
        **extra,
    }
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(path.with_suffix(".json"))  # the JSON is the "finished" marker: written last
    return result


def write_report(out: Path) -> Path:
    results = [json.loads(p.read_text()) for p in sorted(out.glob("*/*.json"))]
    lines = [
        "# Is one agent enough? Single policies trained on a family's training members",
        "",
        "Written by `benchmarks/one_agent.py`: each policy's mean return over 100 fresh episodes per member",
        "(solved = mean >= the family's threshold).",
        "",
    ]
    for family in sorted({r["family"] for r in results}):
        rows = [r for r in results if r["family"] == family]
        names = {split: list(rows[0]["scores"][split]) for split in ("train", "heldout")}
        lines += [
            f"## {family} family (solved = mean >= {rows[0]['threshold']:g})",
            "",
            "| method | seed | env steps | train solved | held-out solved |",
            "|---|---|---|---|---|",
        ]
        for r in sorted(rows, key=lambda r: (METHODS.index(r["method"]), r["seed"])):
            counts = [f"{len(r['solved'][s])}/{len(names[s])}" for s in ("train", "heldout")]
            lines.append(
                f"| {r['method']} | {r['seed']} | {r['env_steps_used']} | {counts[0]} | {counts[1]} |"
            )
        lines += ["", "Per member (100-episode mean, per seed):", ""]
        header = sorted({(r["method"], r["seed"]) for r in rows}, key=lambda k: (METHODS.index(k[0]), k[1]))
        lines += ["| split | member | " + " | ".join(f"{m} s{s}" for m, s in header) + " |"]
        lines += ["|---|---|" + "---|" * len(header)]
        by_key = {(r["method"], r["seed"]): r for r in rows}
        for split in ("train", "heldout"):
            for name in names[split]:
                cells = [f"{by_key[k]['scores'][split][name]:.0f}" for k in header]
                lines.append(f"| {split} | {name} | " + " | ".join(cells) + " |")
        lines.append("")
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path


def run_one_agent(args: OneAgentArgs, log: Callable[[str], None] = print) -> Path:
    """Every (family, method, seed) not yet finished; the report's path."""
    out = args.out
    for family in args.family:
        for method in args.methods:
            for seed in args.seeds:
                if (out / family / f"{method}_seed{seed}.json").exists():
                    log(f"{family} {method} seed {seed}: finished, skipped")
                    continue
                r = run_one(family, method, seed, args, out)
                solved = {split: len(names) for split, names in r["solved"].items()}
                log(f"{family} {method} seed {seed}: solved {solved}, {r['wall_seconds']} s")
                write_report(out)
    return write_report(out)
