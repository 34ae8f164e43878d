"""A third tier over the family tops: a top that writes each family middle's output bias.

The middles are the trained two-tier conditioned tops of several task families (one per family,
each a linear PPO policy from a probe of a member to that member's leaf weights: ``transfer-tops``).
The top is a REIN-2 meta-learner one level up, the factory's design (docs/record/factory.md): its
action is one offset per middle output, added to that middle's output bias (in units of the
middle's own policy std, times ``scale``), so every member of a family gets the same shift. Each
top step writes its offsets into every middle, scores the leaf each middle then writes for each of
its family's training members on ``episodes`` greedy episodes, and is rewarded with the mean over
families of the mean normalised score ((score - random) / (solved - random)). The top's screening
steps are its pre-training cost, charged on top of the middles'.

Then each family's held-out members race (``transfer.adapt.race_adaptive``, the family's own
adaptation setting) twice on the same seed: under the middle as it was (two tiers) and under the
middle with the top's deterministic offsets written into its bias (three tiers). The study function
``three-tier-families`` (``benchmarks/studies/transfer_three_tier*.yaml``).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field
from stable_baselines3 import PPO

from rein2_tiers.config.references import normalize
from rein2_tiers.errors import Rein2Error
from rein2_tiers.evaluation import make_backend
from rein2_tiers.evaluation.accounting import capped
from rein2_tiers.evaluation.base import Backend
from rein2_tiers.experiments.one_step import NOTHING, OneStepEnv
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import (
    family,
    leaf_env_id,
    leaf_of,
    load_transfer,
    resolve,
    score,
    task_context,
    weights_for,
)

TARGET = 2000
"""Inner steps on a new task within which a confirmed solver counts (the transfer record's bar)."""


class Middle(BaseModel):
    """One family: its conditioned-top config, the folder of its trained tops, its race setting."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    config: Path
    tops: Path
    """A ``transfer-tops`` variant folder: ``models/seed<S>.zip`` and ``seed<S>.json``."""
    adapt: Adapt = Adapt()


class ThreeTierArgs(BaseModel):
    """The middles, the seed, the top's training, the races' budget, where the result goes."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    middles: list[Middle] = Field(min_length=1)
    seed: int = 0
    top_steps: int = Field(default=256, ge=0, le=100_000)
    """Top meta-steps (one write of every middle each); 0: the untrained top's offsets (zero mean)."""
    episodes: int = Field(default=3, gt=0, le=100)
    scale: float = Field(default=1.0, gt=0)
    """An offset of 1 moves a middle's output by ``scale`` times that middle's policy std."""
    log_std: float = -1.0
    learning_rate: float = Field(default=3e-3, gt=0)
    n_steps: int = Field(default=8, ge=2, le=1024)
    budget: int = Field(default=20_000, gt=0)
    variant: str = Field(default="three_tier", pattern=r"^[\w.-]+$")
    out: Path = Path("rein2_results/three_tier")


class _Family:
    """A middle on one seed: its model, its training members' contexts and leaves, its output std."""

    def __init__(self, middle: Middle, seed: int, backend: Backend) -> None:
        path = middle.tops / "models" / f"seed{seed}.zip"
        if not path.is_file():
            raise Rein2Error(
                f"three-tier-families: no trained middle at {path} (run its transfer-tops study)"
            )
        self.middle, self.cfg = middle, load_transfer(middle.config)
        self.model = PPO.load(path, device="cpu")
        self.std = self.model.policy.log_std.detach().exp().numpy().astype(np.float64)
        self.env_id = leaf_env_id(self.cfg.run)
        self.members = []
        for kwargs in (resolve(m, self.env_id) for m in self.cfg.members):
            env, obs, _cost = task_context(self.cfg, kwargs, seed, backend)
            mean, _ = self.model.predict(obs, deterministic=True)
            self.members.append((env, np.asarray(mean[0], np.float64)))
        space = self.model.action_space
        self.low, self.high = space.low, space.high  # type: ignore[attr-defined]

    @property
    def size(self) -> int:
        return int(self.std.size)

    def reward(
        self, offset: np.ndarray, backend: Backend, rng: np.random.Generator, n: int
    ) -> tuple[float, int]:
        """Mean normalised score over the training members with ``offset`` written, and its inner steps."""
        scores, steps = [], 0
        for env, mean in self.members:
            action = np.clip(mean + offset, self.low, self.high).astype(np.float32)
            value, used = score(backend, leaf_of(env), weights_for(env, action), rng.integers(0, 2**30, n))
            scores.append(normalize(value, None, self.env_id))
            steps += used
        return float(np.mean(scores)), steps

    def shifted(self, offset: np.ndarray) -> PPO:
        """The middle with ``offset`` added to its output bias (its acting net's last layer)."""
        with torch.no_grad():
            self.model.policy.action_net.bias += torch.as_tensor(offset, dtype=torch.float32)  # type: ignore[operator]
        return self.model


class _TopEnv(OneStepEnv):
    """One top step = one write of every middle: a one-step episode, the reward its families' mean."""

    def __init__(self, families: list[_Family], args: ThreeTierArgs, backend: Backend) -> None:
        self.families, self.args, self.backend = families, args, backend
        size = sum(f.size for f in families)
        self.action_space = gym.spaces.Box(-5.0, 5.0, (size,), np.float32)
        self.rng = np.random.default_rng([args.seed, 0x3713])
        self.steps = 0
        self.rewards: list[float] = []

    def offsets(self, action: np.ndarray) -> list[np.ndarray]:
        out, start = [], 0
        for f in self.families:
            out.append(np.asarray(action[start : start + f.size], np.float64) * f.std * self.args.scale)
            start += f.size
        return out

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        values = []
        for f, offset in zip(self.families, self.offsets(action), strict=True):
            value, used = f.reward(offset, self.backend, self.rng, self.args.episodes)
            values.append(value)
            self.steps += used
        reward = float(np.mean(values))
        self.rewards.append(reward)
        return NOTHING.copy(), reward, True, False, {"families": values}


def _race(
    family_: _Family, model: PPO, seed: int, budget: int, backend: Backend
) -> dict[str, dict[str, Any]]:
    out = {}
    for name, kwargs in family(family_.cfg).heldout().items():
        result = race_adaptive(family_.cfg, model, kwargs, seed, budget, backend, family_.middle.adapt)
        out[name] = {"steps": result.steps, "how": result.how, "zero_shot": result.zero_shot_score}
    return out


def run_three_tier(args: ThreeTierArgs) -> None:
    """Train the top over the seed's middles, then race every held-out member under two and three tiers."""
    torch.set_num_threads(1)
    path = args.out / args.variant / f"seed{args.seed}.json"
    if path.exists():
        return
    start = time.time()
    backend = make_backend("vector")
    families = [_Family(m, args.seed, backend) for m in args.middles]
    env = _TopEnv(families, args, backend)
    top = PPO(
        "MlpPolicy", env, n_steps=args.n_steps, batch_size=args.n_steps, n_epochs=10, gamma=0.0,
        learning_rate=args.learning_rate, ent_coef=0.0, seed=args.seed, device="cpu",
        policy_kwargs={"net_arch": [], "log_std_init": args.log_std},
    )  # fmt: skip
    if args.top_steps:
        top.learn(total_timesteps=args.top_steps)
    action, _ = top.predict(NOTHING[None], deterministic=True)
    offsets = env.offsets(np.asarray(action[0]))
    result: dict[str, Any] = {
        "seed": args.seed,
        "variant": args.variant,
        "args": json.loads(args.model_dump_json()),
    }
    result["top_inner_steps"] = env.steps
    result["top_rewards"] = env.rewards
    result["families"] = {}
    for f, offset in zip(families, offsets, strict=True):
        two = _race(f, f.model, args.seed, args.budget, backend)
        three = _race(f, f.shifted(offset), args.seed, args.budget, backend)
        pretrain = json.loads((f.middle.tops / f"seed{args.seed}.json").read_text())["pretrain_inner_steps"]
        result["families"][f.env_id] = {
            "middle_inner_steps": pretrain, "offset": offset.tolist(), "two_tier": two, "three_tier": three,
        }  # fmt: skip
    backend.close()
    result["within"] = {
        k: {name: _within(f[k]) for name, f in result["families"].items()} for k in ("two_tier", "three_tier")
    }
    result["seconds"] = round(time.time() - start, 1)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=1))
    within = {k: sum(v.values()) for k, v in result["within"].items()}
    print(
        f"three-tier seed {args.seed}: solved within {TARGET}: "
        f"two tiers {within['two_tier']}, three tiers {within['three_tier']}"
    )


def _within(races: dict[str, dict[str, Any]]) -> int:
    return sum(r["steps"] is not None and r["steps"] <= TARGET for r in races.values())


class ThreeTierReportArgs(BaseModel):
    """A results folder, its variants' folders below it (``<variant>/seed<S>.json``), the report."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    root: Path
    variants: list[str] = Field(min_length=1)
    out: Path | None = None
    """Default: ``three_tier_report.md`` in ``root``."""


def paired_difference(
    two: np.ndarray, three: np.ndarray, resamples: int = 10_000
) -> tuple[float, float, float]:
    """The mean per-seed difference (three - two) of solved pairs, with its 95 % bootstrap interval
    over seeds."""
    d = np.asarray(three, np.float64) - np.asarray(two, np.float64)
    picks = np.random.default_rng(0).integers(0, len(d), size=(resamples, len(d)))
    low, high = np.percentile(d[picks].mean(axis=1), [2.5, 97.5])
    return float(d.mean()), float(low), float(high)


def variant_lines(folder: Path, title: str) -> list[str]:
    """One variant's table: per seed and family, pairs solved within ``TARGET`` under two and three
    tiers; the totals, the paired difference with its interval, each tier's pre-training cost."""
    runs = sorted((json.loads(p.read_text()) for p in folder.glob("seed*.json")), key=lambda r: r["seed"])
    if not runs:
        return [f"## {title}", "", "No finished seed yet.", ""]
    names = list(runs[0]["within"]["two_tier"])
    header = " | ".join(f"{n}: two / three" for n in names)
    lines = [
        f"## {title}",
        "",
        f"| seed | {header} | all: two / three | top's inner steps |",
        "|---" * (len(names) + 3) + "|",
    ]
    two_all, three_all = [], []
    for r in runs:
        two, three = r["within"]["two_tier"], r["within"]["three_tier"]
        two_all.append(sum(two.values()))
        three_all.append(sum(three.values()))
        cells = " | ".join(f"{two[n]} / {three[n]}" for n in names)
        lines.append(
            f"| {r['seed']} | {cells} | {two_all[-1]} / {three_all[-1]} | {r['top_inner_steps']:,} |"
        )
    faster, slower = _faster_slower(runs)
    solved = {k: sum(_solved(r, k) for r in runs) for k in ("two_tier", "three_tier")}
    first = float(np.mean([np.mean(r["top_rewards"][:32]) for r in runs if r["top_rewards"]] or [np.nan]))
    last = float(np.mean([np.mean(r["top_rewards"][-32:]) for r in runs if r["top_rewards"]] or [np.nan]))
    members = sum(len(runs[0]["families"][n]["two_tier"]) for n in names)
    mean, low, high = paired_difference(np.array(two_all), np.array(three_all))
    middles = {n: int(np.mean([r["families"][n]["middle_inner_steps"] for r in runs])) for n in names}
    top = int(np.mean([r["top_inner_steps"] for r in runs]))
    return [
        *lines,
        "",
        f"- Within {TARGET:,}: two tiers {sum(two_all)}, three tiers {sum(three_all)} of "
        f"{members * len(runs)} pairs ({len(runs)} seeds x {members} held-out members).",
        f"- Three minus two, per seed: {mean:+.2f} pairs [{low:+.2f}, {high:+.2f}] "
        "(95 % bootstrap over seeds).",
        f"- Within the budget: two tiers {solved['two_tier']}, three tiers {solved['three_tier']}.",
        f"- Inner steps to a solver (unsolved = the budget): three tiers faster on {faster} pairs, "
        f"slower on {slower}, the same on the rest.",
        f"- The top's reward, mean over seeds of its first / last 32 steps: {first:.3f} / {last:.3f}.",
        "- Pre-training inner steps per seed (mean): the middles "
        + ", ".join(f"{n} {v:,}" for n, v in middles.items())
        + f"; the third tier adds {top:,}.",
        "",
    ]


def _solved(run: dict[str, Any], tiers: str) -> int:
    """Held-out pairs of one seed confirmed within the race budget under ``tiers``."""
    return sum(r["steps"] is not None for f in run["families"].values() for r in f[tiers].values())


def _faster_slower(runs: list[dict[str, Any]]) -> tuple[int, int]:
    """Pairs whose race took fewer / more inner steps under three tiers than under two."""
    faster = slower = 0
    for r in runs:
        budget = r["args"]["budget"]
        for f in r["families"].values():
            for name, two in f["two_tier"].items():
                a, b = capped(two["steps"], budget), capped(f["three_tier"][name]["steps"], budget)
                faster, slower = faster + (b < a), slower + (b > a)
    return faster, slower


def run_three_tier_report(args: ThreeTierReportArgs) -> None:
    """``three_tier_report.md``: a table per variant (:func:`variant_lines`)."""
    lines = [
        f"# Three tiers against two: {args.root.resolve().name}",
        "",
        f"Held-out member x seed pairs confirmed a solver within {TARGET:,} inner steps on the new task,",
        "under each family's two-tier conditioned top (the middle) as it is, and under the same middle",
        "with the third tier's offsets written into its output bias. Written by the study function",
        "`three-tier-report` from the `<variant>/seed*.json` of `three-tier-families`.",
        "",
    ]
    for variant in args.variants:
        lines += variant_lines(args.root / variant, variant)
    out = args.out or args.root / "three_tier_report.md"
    out.write_text("\n".join(lines))
    print(out.read_text(), end="")


__all__ = [
    "Middle",
    "ThreeTierArgs",
    "ThreeTierReportArgs",
    "paired_difference",
    "run_three_tier",
    "run_three_tier_report",
]
