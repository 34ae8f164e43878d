"""The fair race: inner-env steps until a first CONFIRMED solver, by one harness for every algorithm.

REIN-2's cost is inner-environment steps (every meta-step is N whole episodes), so its baselines are
raced on the same axis. For each env x algo x seed the algorithm trains; every ``--every`` env steps
its current greedy policy plays 10 fresh episodes; when that mean reaches the env's solve threshold
(CartPole-v1 475, Acrobot-v1 -100, MountainCar-v0 -110) the same policy plays 100 more fresh episodes,
and the run stops at the first policy whose 100-episode mean passes too (or at ``--budget``).

    python benchmarks/race.py --env CartPole-v1 --algos ppo a2c dqn ars cmaes --seeds 10 11 12 \\
        --budget 200000 --every 2500 --out benchmarks/results/race/

Algorithms: SB3 PPO, A2C, DQN and sb3-contrib ARS with RL Zoo hyperparameters (``ZOO`` below), and
CMA-ES (the ``cma`` package) over the very network REIN-2 writes: an SB3 DQN ``MlpPolicy`` Q-net
[64, 64] (its ``q_net`` weights only, 4 610 on CartPole), all weights searched from SB3's
initialisation, each candidate scored greedily (argmax) on N = 10 episodes, every one of those
episodes counted as cost; ``cmaes_linear``: the same over the linear Q-net (``net_arch: []``) that the
``*_linear_best`` configs write. Needs the ``[bench]`` extra (``pip install -e '.[bench]'``).

Accounting, the same for all: the env steps are the algorithm's own (SB3 ``num_timesteps``; for
CMA-ES every step of every candidate episode; for REIN-2 every inner step its run plays, screening
and re-checks alike, counted under its evaluation backend). The referee's 10-episode checkpoint
evaluations and 100-episode confirmations are charged to no one but counted apart for every
algorithm (``referee_check_steps``, ``referee_confirm_steps``; ``all_in_env_steps`` adds them to
the own steps of a confirmed solver). A checkpoint every 2 500 steps rounds a fast learner up to a
multiple of 2 500: ``--every 500`` is finer than one ARS update near a CartPole solver (4 episodes).
Episode seeds: the training envs use the run seed (SB3 ``make_vec_env(seed=...)``); CMA-ES fitness
episodes, checkpoint episodes and confirmation episodes are drawn from three disjoint seed ranges,
fresh at every use.

Output per (env, algo, seed) under ``--out/<env>/``: ``<algo>_seed<seed>.json`` (steps to the first
confirmed solver or null, steps to the first 10-episode hit, every confirmation tried, wall seconds,
the hyperparameters) and ``<algo>_seed<seed>.csv`` (columns env_steps, score: the 10-episode curve,
usable as a ``--baseline`` curve). ``--out/report.md`` is rebuilt from all JSON files on every run.
A finished (env, algo, seed) is skipped on rerun unless it was cut short by a smaller budget.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # CPU is shared: one thread per process

import argparse
import csv
import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch

torch.set_num_threads(1)

from stable_baselines3 import A2C, DQN, PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

THRESHOLD = {"CartPole-v1": 475.0, "Acrobot-v1": -100.0, "MountainCar-v0": -110.0}
EVAL_EPISODES = 10
CONFIRM_EPISODES = 100
# Disjoint episode-seed ranges (training envs use the small run seeds themselves).
FITNESS_SEEDS = (2**20, 2**30)
EVAL_SEEDS = (2**30, 2**30 + 2**29)
CONFIRM_SEEDS = (2**30 + 2**29, 2**31 - 1)

# RL Zoo hyperparameters, copied from rl-baselines3-zoo hyperparams/{ppo,a2c,dqn,ars}.yml (master).
# Where the zoo uses a linear schedule (PPO CartPole-v1: learning_rate lin_0.001, clip_range lin_0.2)
# the race uses the constant start value: a schedule needs the run length, and a race that stops at
# its first solver has none. ``normalize`` is the zoo's VecNormalize (obs and reward unless stated);
# the greedy evaluations read observations through the training run's frozen obs statistics.
NORM = {"norm_obs": True, "norm_reward": True}
ARS_TUNED = {  # ars.yml "pendulum-params", reused by the zoo for Acrobot-v1 and MountainCar-v0
    "policy": "MlpPolicy",
    "n_envs": 1,
    "normalize": {"norm_obs": True, "norm_reward": False},
    "kwargs": {
        "learning_rate": 0.018,
        "n_delta": 4,
        "n_top": 1,
        "delta_std": 0.1,
        "policy_kwargs": {"net_arch": [16]},
        "zero_policy": False,
    },
}
ZOO: dict[str, dict[str, dict[str, Any]]] = {
    "ppo": {  # hyperparams/ppo.yml
        "CartPole-v1": {
            "n_envs": 8,
            "kwargs": {
                "n_steps": 32,
                "batch_size": 256,
                "gae_lambda": 0.8,
                "gamma": 0.98,
                "n_epochs": 20,
                "ent_coef": 0.0,
                "learning_rate": 1e-3,  # zoo: lin_0.001
                "clip_range": 0.2,  # zoo: lin_0.2
            },
        },
        "Acrobot-v1": {
            "n_envs": 16,
            "normalize": NORM,
            "kwargs": {"n_steps": 256, "gae_lambda": 0.94, "gamma": 0.99, "n_epochs": 4, "ent_coef": 0.0},
        },
        "MountainCar-v0": {
            "n_envs": 16,
            "normalize": NORM,
            "kwargs": {"n_steps": 16, "gae_lambda": 0.98, "gamma": 0.99, "n_epochs": 4, "ent_coef": 0.0},
        },
    },
    "a2c": {  # hyperparams/a2c.yml
        "CartPole-v1": {"n_envs": 8, "kwargs": {"ent_coef": 0.0}},
        "Acrobot-v1": {"n_envs": 16, "normalize": NORM, "kwargs": {"ent_coef": 0.0}},
        "MountainCar-v0": {"n_envs": 16, "normalize": NORM, "kwargs": {"ent_coef": 0.0}},
    },
    "dqn": {  # hyperparams/dqn.yml
        "CartPole-v1": {
            "kwargs": {
                "learning_rate": 2.3e-3,
                "batch_size": 64,
                "buffer_size": 100_000,
                "learning_starts": 1000,
                "gamma": 0.99,
                "target_update_interval": 10,
                "train_freq": 256,
                "gradient_steps": 128,
                "exploration_fraction": 0.16,
                "exploration_final_eps": 0.04,
                "policy_kwargs": {"net_arch": [256, 256]},
            },
        },
        "Acrobot-v1": {
            "kwargs": {
                "learning_rate": 6.3e-4,
                "batch_size": 128,
                "buffer_size": 50_000,
                "learning_starts": 0,
                "gamma": 0.99,
                "target_update_interval": 250,
                "train_freq": 4,
                "gradient_steps": -1,
                "exploration_fraction": 0.12,
                "exploration_final_eps": 0.1,
                "policy_kwargs": {"net_arch": [256, 256]},
            },
        },
        "MountainCar-v0": {
            "kwargs": {
                "learning_rate": 4e-3,
                "batch_size": 128,
                "buffer_size": 10_000,
                "learning_starts": 1000,
                "gamma": 0.98,
                "target_update_interval": 600,
                "train_freq": 16,
                "gradient_steps": 8,
                "exploration_fraction": 0.2,
                "exploration_final_eps": 0.07,
                "policy_kwargs": {"net_arch": [256, 256]},
            },
        },
    },
    "ars": {  # hyperparams/ars.yml (sb3-contrib ARS)
        "CartPole-v1": {"policy": "LinearPolicy", "n_envs": 1, "kwargs": {"n_delta": 2}},
        "Acrobot-v1": ARS_TUNED,
        "MountainCar-v0": {**ARS_TUNED, "kwargs": {**ARS_TUNED["kwargs"], "n_delta": 8}},
    },
}
# CMA-ES over the inner network REIN-2 writes (SB3 DQN MlpPolicy q_net, default net_arch [64, 64]).
# sigma0 0.1 around SB3's initialisation; separable CMA-ES (diagonal covariance, the ``cma`` option
# CMA_diagonal): full covariance on 4 610+ dimensions costs O(n^2) per sample and O(n^3) per
# eigendecomposition, far more wall time than the episodes themselves. Population: cma's default
# 4 + 3 ln(n) (29 on CartPole).
CMAES = {"sigma0": 0.1, "episodes": 10, "options": {"CMA_diagonal": True}, "net_arch": [64, 64]}
# The same CMA-ES over the linear Q-net (net_arch []) the linear REIN-2 configs write: 9-21 weights, so
# full covariance; sigma0 0.5 (SB3's initialisation of such a layer is ~U(-0.5, 0.5)).
CMAES_LINEAR = {"sigma0": 0.5, "episodes": 10, "options": {}, "net_arch": []}
# REIN-2 itself, on the same clock: the bundled linear formulation
# (configs/<env>_<algo>_dqn_<formulation>.yaml); ``_wide``: the wide-action-Box one (MountainCar, and
# CartPole's PPO).
REIN2 = {
    "rein2_ppo": ("ppo", "linear_best"),
    "rein2_a2c": ("a2c", "linear_best"),
    "rein2_ppo_wide": ("ppo", "linear_wide_best"),
    "rein2_a2c_wide": ("a2c", "linear_wide_best"),
    "rein2_a2c_race": ("a2c", "linear_race"),  # N = 1, for this race (configs/cartpole_a2c_dqn_linear_race)
}
# Further REIN-2 configs raced by name (``--rein2-config NAME=PATH``), e.g. variants in a study.
EXTRA_REIN2: dict[str, Path] = {}
ENV_STEM = {"CartPole-v1": "cartpole", "Acrobot-v1": "acrobot", "MountainCar-v0": "mountaincar"}
CONFIGS = Path(__file__).resolve().parents[1] / "configs"
ALGOS = ["ppo", "a2c", "dqn", "ars", "cmaes", "cmaes_linear", *REIN2]


class Solved(Exception):
    """Raised from inside a learner's loop when the referee confirms a solver."""


class Episodes:
    """Greedy episodes of a batched policy ``act(obs[k, d]) -> actions[k]``, one env per episode."""

    def __init__(self, env_id: str) -> None:
        self.env_id = env_id
        self.envs: list[gym.Env] = []

    def run(self, act: Callable[[np.ndarray], np.ndarray], seeds: Sequence[int]) -> tuple[np.ndarray, int]:
        while len(self.envs) < len(seeds):
            self.envs.append(gym.make(self.env_id))
        envs = self.envs[: len(seeds)]
        obs = np.stack([env.reset(seed=int(s))[0] for env, s in zip(envs, seeds, strict=True)])
        returns = np.zeros(len(seeds))
        active = np.ones(len(seeds), dtype=bool)
        steps = 0
        while active.any():
            idx = np.flatnonzero(active)
            actions = np.asarray(act(obs[idx])).reshape(-1)
            for i, a in zip(idx, actions, strict=True):
                o, r, terminated, truncated, _ = envs[i].step(int(a))
                obs[i] = o
                returns[i] += float(r)
                steps += 1
                if terminated or truncated:
                    active[i] = False
        return returns, steps


class Referee:
    """Checkpoint evaluations (10 episodes) and confirmations (100 episodes) on fresh seeds."""

    def __init__(self, env_id: str, seed: int, every: int, log: str = "") -> None:
        self.log = log  # a prefix for progress lines on stderr, or "" for none
        self.threshold = THRESHOLD[env_id]
        self.episodes = Episodes(env_id)
        self.every, self.next = every, every
        self.eval_rng = np.random.default_rng([seed, 1])
        self.confirm_rng = np.random.default_rng([seed, 2])
        self.curve: list[tuple[int, float]] = []
        self.confirmations: list[dict[str, float]] = []
        self.first_hit: int | None = None
        self.confirmed: int | None = None
        self.extra: dict[str, Any] = {}
        # The referee's own episode steps, charged to no one but reported beside every algorithm's:
        # its 10-episode checkpoints and its 100-episode confirmations, up to the confirmed solver.
        self.checkpoint_steps = 0
        self.confirmation_steps = 0

    def due(self, steps: int) -> bool:
        return steps >= self.next

    def check(self, steps: int, act: Callable[[np.ndarray], np.ndarray]) -> None:
        while self.next <= steps:
            self.next += self.every
        seeds = self.eval_rng.integers(*EVAL_SEEDS, size=EVAL_EPISODES)
        returns, used = self.episodes.run(act, seeds)
        self.checkpoint_steps += used
        score = float(returns.mean())
        self.curve.append((steps, score))
        if self.log:
            print(f"  {self.log} {steps} steps: 10-episode mean {score:.1f}", file=sys.stderr, flush=True)
        if score >= self.threshold:
            self.confirm(steps, act, score)

    def confirm(self, steps: int, act: Callable[[np.ndarray], np.ndarray], score: float) -> None:
        """A policy whose 10-episode mean reached the threshold: 100 fresh episodes; Solved if it holds."""
        if self.first_hit is None:
            self.first_hit = steps
        seeds = self.confirm_rng.integers(*CONFIRM_SEEDS, size=CONFIRM_EPISODES)
        returns, used = self.episodes.run(act, seeds)
        self.confirmation_steps += used
        score100 = float(returns.mean())
        self.confirmations.append({"env_steps": steps, "score_10": score, "score_100": score100})
        if self.log:
            print(f"  {self.log} {steps} steps: 100-episode mean {score100:.1f}", file=sys.stderr, flush=True)
        if score100 >= self.threshold:
            self.confirmed = steps
            raise Solved


class RefereeCallback(BaseCallback):
    def __init__(self, referee: Referee, act: Callable[[np.ndarray], np.ndarray]) -> None:
        super().__init__()
        self.referee, self.act = referee, act

    def _on_step(self) -> bool:
        if self.referee.due(self.num_timesteps):
            self.referee.check(self.num_timesteps, self.act)
        return True


def sb3_run(algo: str, env_id: str, seed: int, budget: int, referee: Referee) -> tuple[int, dict[str, Any]]:
    hp = ZOO[algo][env_id]
    venv = make_vec_env(env_id, n_envs=hp.get("n_envs", 1), seed=seed)
    norm = hp.get("normalize")
    if norm:
        venv = VecNormalize(venv, gamma=hp["kwargs"].get("gamma", 0.99), **norm)
    if algo == "ars":
        from sb3_contrib import ARS

        cls: Any = ARS
    else:
        cls = {"ppo": PPO, "a2c": A2C, "dqn": DQN}[algo]
    model = cls(hp.get("policy", "MlpPolicy"), venv, seed=seed, device="cpu", **hp["kwargs"])

    def act(obs: np.ndarray) -> np.ndarray:
        if isinstance(venv, VecNormalize):
            obs = venv.normalize_obs(obs)
        return model.predict(obs, deterministic=True)[0]

    try:
        model.learn(budget, callback=RefereeCallback(referee, act))
    except Solved:
        pass
    return int(model.num_timesteps), hp


class NumpyQNet:
    """Greedy argmax forward pass of an SB3 DQN q_net (Linear/ReLU stack) from a flat weight vector."""

    def __init__(self, shapes: list[tuple[int, ...]]) -> None:
        self.shapes = shapes

    def layers(self, flat: np.ndarray) -> list[np.ndarray]:
        out, i = [], 0
        for shape in self.shapes:
            n = math.prod(shape)
            out.append(flat[i : i + n].reshape(shape))
            i += n
        return out

    def policy(self, flat: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
        params = self.layers(np.asarray(flat, dtype=np.float64))
        pairs = list(zip(params[0::2], params[1::2], strict=True))

        def act(obs: np.ndarray) -> np.ndarray:
            h = np.asarray(obs, dtype=np.float64)
            for j, (w, b) in enumerate(pairs):
                h = h @ w.T + b
                if j < len(pairs) - 1:
                    h = np.maximum(h, 0.0)
            return h.argmax(axis=1)

        return act


def cmaes_run(
    env_id: str, seed: int, budget: int, referee: Referee, settings: dict[str, Any] = CMAES
) -> tuple[int, dict[str, Any]]:
    import cma

    kwargs = {"net_arch": settings["net_arch"]}
    model = DQN("MlpPolicy", gym.make(env_id), seed=seed, device="cpu", policy_kwargs=kwargs)  # SB3's init
    params = [p.detach().cpu().numpy().astype(np.float64) for p in model.q_net.parameters()]
    net = NumpyQNet([p.shape for p in params])
    x0 = np.concatenate([p.ravel() for p in params])
    options = {**settings["options"], "seed": 1000 + seed, "verbose": -9}
    es = cma.CMAEvolutionStrategy(x0, settings["sigma0"], options)
    fitness_rng = np.random.default_rng([seed, 0])
    episodes = Episodes(env_id)
    steps, generation = 0, 0
    referee.extra = {"n_weights": int(x0.size), "popsize": int(es.popsize), "first_candidate_hit": None}
    try:
        while steps < budget:
            candidates = es.ask()
            fits: list[float] = []
            for x in candidates:
                seeds = fitness_rng.integers(*FITNESS_SEEDS, size=settings["episodes"])
                returns, n = episodes.run(net.policy(x), seeds)
                steps += n
                fits.append(float(returns.mean()))
                if fits[-1] >= referee.threshold and referee.extra["first_candidate_hit"] is None:
                    referee.extra["first_candidate_hit"] = steps
                if referee.due(steps):
                    referee.check(steps, net.policy(es.mean))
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


class CountingBackend:
    """An evaluation backend that counts every inner-env step it runs (screening and re-checks alike)."""

    def __init__(self, inner: Any) -> None:
        self.inner, self.steps = inner, 0

    def evaluate(self, jobs: Sequence[Any]) -> list[Any]:
        results = self.inner.evaluate(jobs)
        self.steps += sum(int(r.steps) for r in results)
        return results

    def close(self) -> None:
        self.inner.close()


class Rein2Referee(BaseCallback):
    """REIN-2 on the referee's clock: inner-env steps to the first generated agent confirmed a solver.

    Every generated agent is screened by REIN-2 itself on its N episodes (paid for in inner steps);
    one whose screening mean reaches the threshold plays the referee's 100 fresh episodes, like a
    baseline's 10-episode checkpoint hit. Every ``every`` inner steps the referee also scores the
    best screened agent so far on 10 episodes, for the curve. Charged: every inner step the run's
    evaluation backend plays, read from a :class:`CountingBackend` under it: the screening episodes
    (the outer env's ``inner_steps``) and the training loop's re-checks of new bests (the rest).
    """

    def __init__(self, referee: Referee, net: NumpyQNet, budget: int, counter: CountingBackend) -> None:
        super().__init__()
        self.referee, self.net, self.budget, self.counter = referee, net, budget, counter
        self.screen_steps, self.best, self.best_flat = 0, -math.inf, None
        self.solved, self.charged = False, 0

    @property
    def steps(self) -> int:
        """Every inner step played so far (the recorder's re-checks of this step included)."""
        return self.counter.steps

    def _on_step(self) -> bool:
        try:
            for info in self.locals["infos"]:
                self.screen_steps += int(info["inner_steps"])
                (score,) = info["scores"].values()
                (flat,) = info["generated"].values()
                if score > self.best:
                    self.best, self.best_flat = float(score), np.array(flat, dtype=np.float64)
                if score >= self.referee.threshold:
                    self.referee.confirm(self.steps, self.net.policy(np.asarray(flat, np.float64)), score)
            if self.referee.due(self.steps) and self.best_flat is not None:
                self.referee.check(self.steps, self.net.policy(self.best_flat))
        except Solved:
            self.solved = True
        self.charged = self.steps  # the run's own steps so far (not its final check after the race)
        return not self.solved and self.steps < self.budget


def rein2_config(algo: str, env_id: str) -> Path:
    """The bundled config an ``rein2_*`` algo races with, or a ``--rein2-config`` one."""
    if algo in EXTRA_REIN2:
        return EXTRA_REIN2[algo]
    meta_algo, formulation = REIN2[algo]
    path = CONFIGS / f"{ENV_STEM[env_id]}_{meta_algo}_dqn_{formulation}.yaml"
    if not path.is_file():
        raise SystemExit(f"race: {algo} has no config for {env_id} ({path.relative_to(CONFIGS.parent)})")
    return path


def rein2_run(algo: str, env_id: str, seed: int, budget: int, referee: Referee) -> tuple[int, dict[str, Any]]:
    import tempfile

    import yaml

    from rein2_tiers.config import parse_config
    from rein2_tiers.evaluation import make_backend
    from rein2_tiers.run import train

    path = rein2_config(algo, env_id)
    data = yaml.safe_load(path.read_text())
    leaf_env = data["hierarchy"]["nodes"][1]["env"]  # an id, or {id, kwargs} (e.g. a screening cap)
    if (leaf_env["id"] if isinstance(leaf_env, dict) else leaf_env) != env_id:
        raise SystemExit(f"race: {path} trains on {leaf_env}, not {env_id}")
    data["seed"] = seed
    data["evaluation"]["final_episodes"] = 1  # the referee scores the agents, not the run's final check
    data["train"].update(meta_steps=budget, log_formats=["csv"], progress_bar=False, checkpoint_every=budget)
    assert data["hierarchy"]["nodes"][1]["learner"]["net_arch"] == [], "the race reads a linear Q-net"
    env = gym.make(env_id)
    n_in, n_out = int(env.observation_space.shape[0]), int(env.action_space.n)
    env.close()
    net = NumpyQNet([(n_out, n_in), (n_out,)])  # torch's Linear layout: the flat vector REIN-2 writes
    counter = CountingBackend(make_backend(data["evaluation"].get("backend", "vector")))
    callback = Rein2Referee(referee, net, budget, counter)
    try:
        with tempfile.TemporaryDirectory() as out:
            train(parse_config(data), out_dir=out, backend=counter, callbacks={"meta": callback})
    finally:
        counter.close()
    referee.extra["screen_env_steps"] = callback.screen_steps
    referee.extra["recheck_env_steps"] = callback.charged - callback.screen_steps
    shown = path.relative_to(CONFIGS.parent) if path.is_relative_to(CONFIGS.parent) else path
    return callback.charged, {"config": str(shown), "best_screen": callback.best}


def stem(out: Path, env_id: str, algo: str, seed: int) -> Path:
    return out / env_id / f"{algo}_seed{seed}"


def finished(path: Path, budget: int) -> bool:
    if not path.with_suffix(".json").exists():
        return False
    result = json.loads(path.with_suffix(".json").read_text())
    return result["confirmed_env_steps"] is not None or result["budget"] >= budget


def race_one(
    env_id: str,
    algo: str,
    seed: int,
    budget: int,
    every: int,
    out: str,
    verbose: bool = False,
    rein2_configs: dict[str, Path] | None = None,
) -> dict[str, Any]:
    torch.set_num_threads(1)
    EXTRA_REIN2.update(rein2_configs or {})  # a worker process starts without the parent's
    path = stem(Path(out), env_id, algo, seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    referee = Referee(env_id, seed, every, log=f"{env_id} {algo} seed {seed}:" if verbose else "")
    start = time.perf_counter()
    if algo in ("cmaes", "cmaes_linear"):
        used, hp = cmaes_run(env_id, seed, budget, referee, CMAES if algo == "cmaes" else CMAES_LINEAR)
    elif algo in REIN2 or algo in EXTRA_REIN2:
        used, hp = rein2_run(algo, env_id, seed, budget, referee)
    else:
        used, hp = sb3_run(algo, env_id, seed, budget, referee)
    result = {
        "env": env_id,
        "algo": algo,
        "seed": seed,
        "threshold": referee.threshold,
        "budget": budget,
        "every": every,
        "confirmed_env_steps": referee.confirmed,
        "first_hit_env_steps": referee.first_hit,
        "env_steps_used": used,
        "confirmations": referee.confirmations,
        "referee_check_steps": referee.checkpoint_steps,
        "referee_confirm_steps": referee.confirmation_steps,
        "all_in_env_steps": None
        if referee.confirmed is None
        else referee.confirmed + referee.checkpoint_steps + referee.confirmation_steps,
        "final_score_10": referee.curve[-1][1] if referee.curve else None,
        "wall_seconds": round(time.perf_counter() - start, 1),
        "hyperparameters": hp,
        **referee.extra,
    }
    with open(path.with_suffix(".csv"), "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["env_steps", "score"])
        writer.writerows((s, round(m, 3)) for s, m in referee.curve)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(path.with_suffix(".json"))  # the JSON is the "finished" marker: written last
    return result


def _steps(v: float | None) -> str:
    return "—" if v is None or math.isinf(v) else f"{v / 1000:.1f}k"


def _median(values: list[int | None]) -> float | None:
    """Median with an unsolved seed counted as infinitely slow; None if the median seed is unsolved."""
    if not values:
        return None
    m = float(np.median([math.inf if v is None else v for v in values]))
    return None if math.isinf(m) or math.isnan(m) else m


def write_report(out: Path) -> Path:
    results = [json.loads(p.read_text()) for p in sorted(out.glob("*/*.json"))]
    lines = [
        "# The fair race: env steps to a first confirmed solver",
        "",
        "Written by `benchmarks/race.py`. A solver is a greedy policy whose 10-episode checkpoint mean",
        "reaches the threshold and whose mean over 100 further fresh episodes does too (for REIN-2: a",
        'generated agent whose own screening mean reaches it, then the same 100 episodes). "confirmed":',
        "the algorithm's own env steps at that solver (for CMA-ES every candidate episode; for REIN-2 every",
        'screening and re-check episode). The referee\'s steps are counted apart: "checks" (its',
        '10-episode checkpoints every `--every` steps) and "confirms" (its 100-episode confirmations),',
        'up to the solver; "all-in" is their sum with the algorithm\'s own. Medians count an unsolved',
        "seed as slower than any solved one (— when the median seed is unsolved).",
        "",
    ]
    for env_id in sorted({r["env"] for r in results}, key=list(THRESHOLD).index):
        rows = [r for r in results if r["env"] == env_id]
        budgets = sorted({r["budget"] for r in rows})
        everies = sorted({r.get("every", 0) for r in rows})
        lines += [
            f"## {env_id} (threshold {THRESHOLD[env_id]:g}, budget {', '.join(map(str, budgets))} env steps,"
            f" checks every {', '.join(map(str, everies))})",
            "",
            "| algo | solved | median confirmed | per seed confirmed | median all-in | median checks"
            " | median confirms | median 10-ep hit | per seed 10-ep hit | wall s |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        order = [*ALGOS, *sorted({r["algo"] for r in rows} - set(ALGOS))]
        for algo in [a for a in order if any(r["algo"] == a for r in rows)]:
            mine = sorted((r for r in rows if r["algo"] == algo), key=lambda r: r["seed"])
            conf = [r["confirmed_env_steps"] for r in mine]
            hits = [r["first_hit_env_steps"] for r in mine]
            per_c = ", ".join(f"{r['seed']}: {_steps(r['confirmed_env_steps'])}" for r in mine)
            per_h = ", ".join(f"{r['seed']}: {_steps(r['first_hit_env_steps'])}" for r in mine)
            wall = sum(r["wall_seconds"] for r in mine)
            solved = sum(c is not None for c in conf)
            referee = [_steps(_median(_referee(mine, k))) for k in ("all_in", "check", "confirm")]
            lines.append(
                f"| {algo} | {solved}/{len(mine)} | {_steps(_median(conf))} | {per_c} | {' | '.join(referee)}"
                f" | {_steps(_median(hits))} | {per_h} | {wall:.0f} |"
            )
        for cma_algo in ("cmaes", "cmaes_linear"):
            cma_rows = sorted((r for r in rows if r["algo"] == cma_algo), key=lambda r: r["seed"])
            if cma_rows:
                first = ", ".join(f"{r['seed']}: {_steps(r.get('first_candidate_hit'))}" for r in cma_rows)
                lines += [
                    "",
                    f"{cma_algo}, first candidate whose own 10 fitness episodes reach the threshold: "
                    f"{first}.",
                ]
        lines.append("")
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path


def _referee(rows: list[dict[str, Any]], kind: str) -> list[int | None]:
    """Per seed: all-in steps, or the referee's check / confirm steps, None when unsolved (or not
    recorded: results written before the referee counted its steps)."""
    key = {"all_in": "all_in_env_steps", "check": "referee_check_steps", "confirm": "referee_confirm_steps"}
    return [r.get(key[kind]) if r["confirmed_env_steps"] is not None else None for r in rows]


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", nargs="+", default=["CartPole-v1"], choices=sorted(THRESHOLD))
    parser.add_argument("--algos", nargs="+", default=None, help=f"of {', '.join(ALGOS)} (default: all)")
    parser.add_argument(
        "--rein2-config",
        nargs="+",
        default=[],
        metavar="NAME=PATH",
        help="race this REIN-2 YAML (a linear inner Q-net) as algo NAME; NAME joins --algos",
    )
    parser.add_argument("--seeds", nargs="+", type=int, default=[10, 11, 12])
    parser.add_argument("--budget", type=int, default=200_000, help="env steps per run")
    parser.add_argument("--every", type=int, default=2500, help="env steps between checkpoints")
    parser.add_argument("--out", default="benchmarks/results/race/")
    parser.add_argument("--verbose", action="store_true", help="every checkpoint's score on stderr")
    parser.add_argument("--workers", type=int, default=1, help="processes at once (at most 2)")
    args = parser.parse_args(argv)
    for item in args.rein2_config:
        name, sep, where = item.partition("=")
        if not sep or not name or not Path(where).is_file():
            parser.error(f"--rein2-config {item!r}: want NAME=PATH of an existing YAML file")
        EXTRA_REIN2[name] = Path(where).resolve()
    if args.algos is None:
        args.algos = [*ALGOS, *EXTRA_REIN2] if not EXTRA_REIN2 else list(EXTRA_REIN2)
    unknown = [a for a in args.algos if a not in ALGOS and a not in EXTRA_REIN2]
    if unknown:
        parser.error(f"--algos: unknown {unknown}; choose from {ALGOS} or a --rein2-config NAME")
    out = Path(args.out)
    jobs = [
        (env_id, algo, seed)
        for env_id in args.env
        for algo in args.algos
        for seed in args.seeds
        if not finished(stem(out, env_id, algo, seed), args.budget)
    ]
    skipped = len(args.env) * len(args.algos) * len(args.seeds) - len(jobs)
    print(f"race: {len(jobs)} runs to do, {skipped} finished ones skipped", flush=True)

    def show(r: dict[str, Any]) -> None:
        print(
            f"{r['env']} {r['algo']} seed {r['seed']}: confirmed {r['confirmed_env_steps']}, "
            f"first 10-ep hit {r['first_hit_env_steps']}, {r['env_steps_used']} steps, {r['wall_seconds']} s",
            flush=True,
        )

    workers = max(1, min(args.workers, 2))
    if workers == 1:
        for job in jobs:
            show(race_one(*job, args.budget, args.every, str(out), args.verbose, EXTRA_REIN2))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            b, e, v = args.budget, args.every, args.verbose
            futures = [pool.submit(race_one, *job, b, e, str(out), v, EXTRA_REIN2) for job in jobs]
            for future in futures:
                show(future.result())
    if out.exists():
        print(f"report: {write_report(out)}")


if __name__ == "__main__":
    main()
