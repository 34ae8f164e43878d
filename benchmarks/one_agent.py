"""Is one agent enough for a CartPole family? The best single policies, scored on every member.

    python benchmarks/one_agent.py --family hard --methods drppo cmaes_linear --seeds 0 1 2 \\
        --ppo-steps 300000 --generations 100 --out benchmarks/results/one_agent/

Two single-agent peers of a factory, both trained on the family's TRAINING members only:

* ``drppo``: domain-randomised SB3 PPO (``MlpPolicy``, RL Zoo CartPole-v1 hyperparameters of
  ``benchmarks/race.py``) on :class:`~rein2_tiers.inner.domain_random.FamilyMixtureEnv`: a training
  member drawn per episode; ``--ppo-steps`` env steps.
* ``cmaes_linear``: CMA-ES (``cma``) over one linear Q-net (``net_arch: []``, argmax, 10 weights,
  from SB3's initialisation, sigma0 0.5 as race.py's ``cmaes_linear``), fitness = the mean over the
  training members of the mean return of ``--fitness-episodes`` fresh episodes each; ``--generations``
  generations; the final policy is the distribution's mean.

Then the policy plays 100 fresh episodes (seeds disjoint from every training and fitness seed) on
EVERY member, training and held-out; a member is solved at a 100-episode mean >= 475. Families:
``hard`` (``hard_training_members`` / ``hard_heldout_members``, sign transforms) and ``easy`` (the
physics-only ``cartpole_variants``, with the issue's two unseen variants as held-out).

Output under ``--out/<family>/``: ``<method>_seed<seed>.json`` (per-member scores, steps used, wall
seconds, hyperparameters, the training curve) and, for ``drppo``, ``drppo_seed<seed>.zip`` (the
trained policy, ~150 kB: the race on new tasks fine-tunes it). ``--out/report.md`` is rebuilt
from all JSON files. A finished (family, method, seed) is skipped on rerun.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # CPU is shared: one thread per process

import argparse
import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
import race

from rein2_tiers.inner.batch import CartPoleFamilyEpisodeBatch
from rein2_tiers.inner.family import cartpole_variants, hard_heldout_members, hard_training_members

THRESHOLD = 475.0
SCORE_EPISODES = 100
SCORE_SEEDS = (2**31 - 2**28, 2**31 - 1)  # inside race.CONFIRM_SEEDS; drawn with rng [seed, 3]
METHODS = ["drppo", "cmaes_linear"]
EASY_HELDOUT = {  # the two unseen variants of issue 22's opening measurement
    "long-heavy-cart": {"length": 0.6, "masscart": 1.5},
    "high-gravity-weak": {"gravity": 11.5, "force_mag": 8.0},
}
Act = Callable[[np.ndarray], np.ndarray]


def family_members(family: str) -> dict[str, dict[str, dict[str, Any]]]:
    """``{"train": {name: kwargs}, "heldout": {...}}`` of ``family`` (``hard`` or ``easy``)."""
    if family == "hard":
        return {"train": hard_training_members(), "heldout": hard_heldout_members()}
    if family == "easy":
        return {"train": cartpole_variants(), "heldout": {k: dict(v) for k, v in EASY_HELDOUT.items()}}
    raise SystemExit(f"one_agent: unknown family {family!r}; known: hard, easy")


class MemberEpisodes:
    """``race.Episodes.run``'s contract on one member, through the numpy batch (bit-identical to
    ``gymnasium.make("CartPoleFamily-v0", **kwargs)``, ``tests/test_hard_family.py``), so a
    race.Referee can score policies on family members: ``referee.episodes = MemberEpisodes(kw)``."""

    def __init__(self, kwargs: dict[str, Any]) -> None:
        self.kwargs = dict(kwargs)

    def run(self, act: Act, seeds: Sequence[int]) -> tuple[np.ndarray, int]:
        batch = CartPoleFamilyEpisodeBatch(len(seeds), **self.kwargs)
        obs = batch.reset([int(s) for s in seeds])
        returns = np.zeros(len(seeds))
        steps = 0
        while batch.active.size:
            idx = batch.active
            obs, rewards, _ = batch.step(np.asarray(act(obs), dtype=np.int64).reshape(-1))
            returns[idx] += rewards
            steps += len(idx)
        return returns, steps


def score_members(
    act: Act, members: dict[str, dict[str, Any]], rng: np.random.Generator, episodes: int = SCORE_EPISODES
) -> dict[str, float]:
    """``episodes`` fresh episodes per member: name -> mean return."""
    out = {}
    for name, kwargs in members.items():
        seeds = rng.integers(*SCORE_SEEDS, size=episodes)
        out[name] = round(float(MemberEpisodes(kwargs).run(act, seeds)[0].mean()), 2)
    return out


def sb3_act(model: Any) -> Act:
    return lambda obs: model.predict(obs, deterministic=True)[0]


def train_drppo(
    members: list[dict[str, Any]], seed: int, steps: int, curve_every: int = 10_000
) -> tuple[Any, dict[str, Any], list[tuple[int, float]]]:
    """Domain-randomised PPO (zoo CartPole-v1 settings) on the mixture of ``members``."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env

    from rein2_tiers.inner.domain_random import FamilyMixtureEnv

    hp = race.ZOO["ppo"]["CartPole-v1"]
    venv = make_vec_env(lambda: FamilyMixtureEnv(members), n_envs=hp["n_envs"], seed=seed)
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
    return model, {"n_envs": hp["n_envs"], **hp["kwargs"], "ppo_steps": steps}, curve


def linear_act(flat: np.ndarray) -> Act:
    """The argmax policy of a linear Q-net (torch Linear layout: weight (2, 4), then bias (2,))."""
    return race.NumpyQNet([(2, 4), (2,)]).policy(flat)


def cmaes_family(
    members: list[dict[str, Any]], seed: int, generations: int, episodes: int
) -> tuple[np.ndarray, dict[str, Any], list[tuple[int, float]], int]:
    """CMA-ES over one linear Q-net on the members' mean score; returns the mean policy's weights."""
    import cma
    from stable_baselines3 import DQN

    from rein2_tiers.inner.domain_random import FamilyMixtureEnv

    init = DQN(
        "MlpPolicy", FamilyMixtureEnv(members[:1]), seed=seed, device="cpu", policy_kwargs={"net_arch": []}
    )
    x0 = np.concatenate([p.detach().numpy().astype(np.float64).ravel() for p in init.q_net.parameters()])
    settings = race.CMAES_LINEAR
    es = cma.CMAEvolutionStrategy(
        x0, settings["sigma0"], {**settings["options"], "seed": 1000 + seed, "verbose": -9}
    )
    rng = np.random.default_rng([seed, 0])
    runners = [MemberEpisodes(kw) for kw in members]
    curve: list[tuple[int, float]] = []
    steps = 0
    for _ in range(generations):
        candidates = es.ask()
        fits = []
        for x in candidates:
            means = []
            for runner in runners:
                returns, n = runner.run(linear_act(x), rng.integers(*race.FITNESS_SEEDS, size=episodes))
                steps += n
                means.append(returns.mean())
            fits.append(float(np.mean(means)))
        es.tell(candidates, [-f for f in fits])
        curve.append((steps, max(fits)))
    hp = {
        "sigma0": settings["sigma0"],
        "popsize": int(es.popsize),
        "generations": generations,
        "episodes": episodes,
    }
    return np.asarray(es.mean), hp, curve, steps


def run_one(family: str, method: str, seed: int, args: argparse.Namespace, out: Path) -> dict[str, Any]:
    torch.set_num_threads(1)
    members = family_members(family)
    train = list(members["train"].values())
    start = time.perf_counter()
    path = out / family / f"{method}_seed{seed}"
    path.parent.mkdir(parents=True, exist_ok=True)
    if method == "drppo":
        model, hp, curve = train_drppo(train, seed, args.ppo_steps)
        model.save(path.with_suffix(".zip"))
        act, used = sb3_act(model), int(model.num_timesteps)
        extra: dict[str, Any] = {}
    else:
        flat, hp, curve, used = cmaes_family(train, seed, args.generations, args.fitness_episodes)
        act, extra = linear_act(flat), {"weights": [round(float(v), 5) for v in flat]}
    rng = np.random.default_rng([seed, 3])
    scores = {split: score_members(act, kw, rng, args.score_episodes) for split, kw in members.items()}
    result = {
        "family": family,
        "method": method,
        "seed": seed,
        "env_steps_used": used,
        "threshold": THRESHOLD,
        "score_episodes": args.score_episodes,
        "scores": scores,
        "solved": {split: sorted(n for n, s in sc.items() if s >= THRESHOLD) for split, sc in scores.items()},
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
        f"(solved = mean >= {THRESHOLD:g}).",
        "",
    ]
    for family in sorted({r["family"] for r in results}):
        rows = [r for r in results if r["family"] == family]
        names = {split: list(rows[0]["scores"][split]) for split in ("train", "heldout")}
        lines += [
            f"## {family} family",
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


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--family", nargs="+", default=["hard"], choices=["hard", "easy"])
    parser.add_argument("--methods", nargs="+", default=METHODS, choices=METHODS)
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--ppo-steps", type=int, default=300_000, help="drppo: env steps of training")
    parser.add_argument("--generations", type=int, default=100, help="cmaes_linear: CMA-ES generations")
    parser.add_argument("--fitness-episodes", type=int, default=5, help="cmaes_linear: episodes per member")
    parser.add_argument(
        "--score-episodes", type=int, default=SCORE_EPISODES, help="fresh episodes per member"
    )
    parser.add_argument("--out", default="benchmarks/results/one_agent/")
    args = parser.parse_args(argv)
    out = Path(args.out)
    for family in args.family:
        for method in args.methods:
            for seed in args.seeds:
                if (out / family / f"{method}_seed{seed}.json").exists():
                    print(f"{family} {method} seed {seed}: finished, skipped", flush=True)
                    continue
                r = run_one(family, method, seed, args, out)
                solved = {split: len(names) for split, names in r["solved"].items()}
                print(f"{family} {method} seed {seed}: solved {solved}, {r['wall_seconds']} s", flush=True)
                write_report(out)
    if out.exists():
        print(f"report: {write_report(out)}")


if __name__ == "__main__":
    main()
