"""The baseline side of the race on new tasks: inner-env steps ON A NEW MEMBER to a first confirmed solver.

    python benchmarks/transfer_baselines.py --member reversed-angle-long --seeds 17 \\
        --algos drppo_zero drppo_ft ars ppo a2c dqn --budget 50000 --every 500
    python benchmarks/transfer_baselines.py --kwargs '{"force_sign": -1, "length": 0.9}' --seeds 17
    python benchmarks/transfer_baselines.py --member acro-mirror --seeds 17 --algos drppo_zero ars dqn
    python benchmarks/transfer_baselines.py --family AcrobotFamily-v0 --kwargs '{"torque_sign": -1}'
    rein2 study run benchmarks/studies/transfer_heldout_baselines.yaml   # paired with the factory's race
    rein2 study run benchmarks/studies/transfer_acrobot_baselines.yaml   # the same on the Acrobot family

The study files are the held-out studies (every held-out member x seeds 10-15, the factory race's
pairs, budget 20 000), one trial per (member, algo, seed); ``benchmarks/transfer_paired.py`` pairs
them with the factory's race.

Any family of ``rein2_tiers.inner.families`` (CartPoleFamily-v0, AcrobotFamily-v0): a named
member is looked up in every family's training and held-out members; ``--kwargs`` is a member of
``--family``. The referee and the RL Zoo hyperparameters are ``benchmarks/race.py``'s (imported, not
copied), the latter of the family's base env (CartPole-v1, Acrobot-v1: the env whose physics the
family's default member is): every ``--every`` env steps the current greedy policy plays 10 fresh
episodes; at a 10-episode mean >= the family env spec's ``reward_threshold`` (CartPole 475, Acrobot
-100) it plays 100 more, and the run stops at the first policy whose 100-episode mean passes too.
The episodes are the member's (the family env with its kwargs, through the bit-identical numpy
batch). Algorithms:

* ``ars``, ``ppo``, ``a2c``, ``dqn``: from scratch on the member (race.py's ``ZOO`` settings of the
  base env; where the zoo normalises, as on Acrobot, behind a ``VecNormalize`` whose observation
  statistics the greedy policy reads, as ``race.sb3_run`` does).
* ``drppo_zero``: the domain-randomised PPO policy of ``benchmarks/one_agent.py`` (trained on the
  family's training members; seed ``S % 3``'s; on Acrobot read through its saved, frozen
  ``VecNormalize`` statistics), not trained further: its 100-episode score on the member; a solver
  at 0 steps if that reaches the threshold.
* ``drppo_ft``: the same policy fine-tuned on the member with PPO (same zoo settings; on Acrobot its
  saved ``VecNormalize`` statistics go on updating on the member, as its training did), refereed
  from step 0 (the zero-shot check first).

Accounting, two columns: ``confirmed_env_steps`` is the algorithm's own env steps (race.py's
convention); ``confirmed_charged_steps`` adds every referee checkpoint episode before the
confirmation (the 10-episode screens: what the factory pays as its own screening); the 100
confirmation episodes are counted separately (``confirm_steps``). The DR policy's pre-training
(``--dr-model``'s ``env_steps_used``) is reported beside it, not charged to the new task.

Output: ``--out/<member>/<algo>_seed<seed>.json`` (+ ``.csv`` curve); ``--out/report.md``.
A finished (member, algo, seed) is skipped on rerun. Importable: :func:`race_member`.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import one_agent
import race
import torch

from rein2_tiers.errors import Rein2Error
from rein2_tiers.inner.acrobot_family import ACROBOT_FAMILY_ID
from rein2_tiers.inner.families import FAMILIES, TaskFamily, check_kwargs, family_of
from rein2_tiers.inner.family import CARTPOLE_FAMILY_ID

ALGOS = ["drppo_zero", "drppo_ft", "ars", "ppo", "a2c", "dqn"]
BASE_ENV = {spec["env_id"]: spec["base"] for spec in one_agent.FAMILIES.values()}
"""Family env id -> the env whose RL Zoo settings (``race.ZOO``) its baselines use."""
DR_MODELS = {  # family env id -> where benchmarks/one_agent.py saved its DR-PPO agents
    CARTPOLE_FAMILY_ID: one_agent.ROOT / "benchmarks" / "results" / "one_agent" / "hard",
    ACROBOT_FAMILY_ID: one_agent.ROOT / "benchmarks" / "results" / "one_agent_acrobot" / "acrobot",
}


class MemberReferee(race.Referee):
    """race.Referee on a family member (its episodes, its family's threshold); its checkpoint and
    confirmation steps are the base's counters."""

    def __init__(
        self, kwargs: dict[str, Any], seed: int, every: int, log: str = "", env_id: str = CARTPOLE_FAMILY_ID
    ) -> None:
        family = family_of(env_id)
        super().__init__(BASE_ENV[family.env_id], seed, every, log)
        self.threshold = family.threshold  # the family env spec's reward_threshold
        self.episodes = one_agent.MemberEpisodes(kwargs, family.env_id)
        self.charged: int | None = None

    @property
    def episode_steps(self) -> int:
        """Every referee episode step so far."""
        return self.checkpoint_steps + self.confirmation_steps

    @property
    def confirm_steps(self) -> int:
        return self.confirmation_steps

    def confirm(self, steps: int, act: Any, score: float) -> None:
        try:
            super().confirm(steps, act, score)
        except race.Solved:
            self.charged = steps + self.checkpoint_steps  # own steps + every screen before it
            raise


def dr_model_path(seed: int, dr_model: str | None, env_id: str = CARTPOLE_FAMILY_ID) -> Path:
    """``--dr-model``, else one_agent's DR-PPO of the family, training seed ``seed % 3`` (0-2 trained)."""
    path = Path(dr_model) if dr_model else DR_MODELS[family_of(env_id).env_id] / f"drppo_seed{seed % 3}.zip"
    if not path.is_file():
        raise SystemExit(f"transfer_baselines: no DR-PPO model at {path}; run benchmarks/one_agent.py first")
    return path


def _stats_path(model: Path) -> Path:
    """The ``VecNormalize`` statistics one_agent saved beside a DR-PPO zip (where the zoo normalises)."""
    return model.with_suffix(".vecnormalize.pkl")


def _shown(path: Path) -> str:
    """A path relative to the checkout when inside it (results stay portable), else absolute."""
    path = path.resolve()
    return str(path.relative_to(one_agent.ROOT)) if path.is_relative_to(one_agent.ROOT) else str(path)


def _normalized(venv: Any, hp: dict[str, Any], init: Path | None) -> Any:
    """``venv`` behind the zoo's ``VecNormalize`` (a DR-PPO's saved statistics when fine-tuning it)."""
    from stable_baselines3.common.vec_env import VecNormalize

    norm = hp.get("normalize")
    if not norm:
        return venv
    if init is not None:
        if not _stats_path(init).is_file():
            raise SystemExit(f"transfer_baselines: no VecNormalize statistics at {_stats_path(init)}")
        stats = VecNormalize.load(str(_stats_path(init)), venv)
        stats.training = True  # fine-tuning goes on updating them, as the DR training did
        return stats
    return VecNormalize(venv, gamma=hp["kwargs"].get("gamma", 0.99), **norm)


def sb3_member_run(
    algo: str,
    kwargs: dict[str, Any],
    seed: int,
    budget: int,
    referee: MemberReferee,
    init: Path | None = None,
    family: TaskFamily = FAMILIES[CARTPOLE_FAMILY_ID],
) -> tuple[int, dict[str, Any]]:
    """race.sb3_run on a member (``make_vec_env`` with env kwargs), optionally from a saved PPO."""
    from stable_baselines3 import A2C, DQN, PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    hp = race.ZOO[algo][BASE_ENV[family.env_id]]
    venv = make_vec_env(family.env_id, n_envs=hp.get("n_envs", 1), seed=seed, env_kwargs=kwargs)
    venv = _normalized(venv, hp, init)
    if init is not None:
        model: Any = PPO.load(init, env=venv, device="cpu")  # saved with these same zoo settings
        model.set_random_seed(seed)
    elif algo == "ars":
        from sb3_contrib import ARS

        model = ARS(hp.get("policy", "MlpPolicy"), venv, seed=seed, device="cpu", **hp["kwargs"])
    else:
        cls: Any = {"ppo": PPO, "a2c": A2C, "dqn": DQN}[algo]
        model = cls("MlpPolicy", venv, seed=seed, device="cpu", **hp["kwargs"])
    act = one_agent.sb3_act(model, venv if isinstance(venv, VecNormalize) else None)
    try:
        if init is not None:
            referee.check(0, act)  # the zero-shot policy first
        model.learn(budget, callback=race.RefereeCallback(referee, act))
    except race.Solved:
        pass
    return int(model.num_timesteps), hp


def drppo_zero_act(path: Path, kwargs: dict[str, Any], family: TaskFamily) -> Any:
    """The saved DR-PPO's greedy policy, through its frozen ``VecNormalize`` statistics if it has them."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    model = PPO.load(path, device="cpu")
    if not race.ZOO["ppo"][BASE_ENV[family.env_id]].get("normalize"):
        return one_agent.sb3_act(model)
    if not _stats_path(path).is_file():
        raise SystemExit(f"transfer_baselines: no VecNormalize statistics at {_stats_path(path)}")
    stats = VecNormalize.load(str(_stats_path(path)), make_vec_env(family.env_id, env_kwargs=kwargs))
    stats.training = False
    return one_agent.sb3_act(model, stats)


def race_member(
    algo: str,
    member: str,
    kwargs: dict[str, Any],
    seed: int,
    budget: int,
    every: int,
    out: Path | None = None,
    dr_model: str | None = None,
    env_id: str = CARTPOLE_FAMILY_ID,
) -> dict[str, Any]:
    """One (member, algo, seed) race on family ``env_id``'s member ``kwargs``; writes its JSON/CSV
    under ``out/<member>/`` when ``out`` is given."""
    torch.set_num_threads(1)
    family = family_of(env_id)
    referee = MemberReferee(kwargs, seed, every, env_id=family.env_id)
    start = time.perf_counter()
    extra: dict[str, Any] = {}
    if algo in ("drppo_zero", "drppo_ft"):
        path = dr_model_path(seed, dr_model, family.env_id)
        trained = (
            json.loads(path.with_suffix(".json").read_text()) if path.with_suffix(".json").is_file() else {}
        )
        extra = {
            "dr_model": _shown(path),
            "dr_pretrain_steps": trained.get("env_steps_used"),
        }
    hp: dict[str, Any]
    if algo == "drppo_zero":
        act = drppo_zero_act(path, kwargs, family)
        seeds = referee.confirm_rng.integers(*race.CONFIRM_SEEDS, size=race.CONFIRM_EPISODES)
        returns, used_by_confirmation = referee.episodes.run(act, seeds)
        score = float(returns.mean())
        referee.confirmation_steps += used_by_confirmation
        referee.confirmations.append({"env_steps": 0, "score_100": score})
        if score >= referee.threshold:
            referee.confirmed = referee.charged = 0
        used, hp = 0, {}
    else:
        init = path if algo == "drppo_ft" else None
        used, hp = sb3_member_run("ppo" if init else algo, kwargs, seed, budget, referee, init, family)
    result = {
        "member": member,
        "kwargs": kwargs,
        "env_id": family.env_id,
        "algo": algo,
        "seed": seed,
        "threshold": referee.threshold,
        "budget": budget,
        "every": every,
        "confirmed_env_steps": referee.confirmed,
        "confirmed_charged_steps": referee.charged,
        "first_hit_env_steps": referee.first_hit,
        "env_steps_used": used,
        "check_steps": referee.episode_steps - referee.confirm_steps,
        "confirm_steps": referee.confirm_steps,
        "confirmations": referee.confirmations,
        "final_score_10": referee.curve[-1][1] if referee.curve else None,
        "wall_seconds": round(time.perf_counter() - start, 1),
        "hyperparameters": hp,
        **extra,
    }
    if out is not None:
        stem = out / member / f"{algo}_seed{seed}"
        stem.parent.mkdir(parents=True, exist_ok=True)
        with open(stem.with_suffix(".csv"), "w", newline="") as f:
            writer = csv.writer(f, lineterminator="\n")
            writer.writerow(["env_steps", "score"])
            writer.writerows((s, round(m, 3)) for s, m in referee.curve)
        tmp = stem.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(result, indent=1) + "\n")
        tmp.replace(stem.with_suffix(".json"))
    return result


def write_report(out: Path) -> Path:
    steps = race._steps  # the race report's step format
    results = [json.loads(p.read_text()) for p in sorted(out.glob("*/*.json"))]
    lines = [
        "# The race on new tasks: the baselines",
        "",
        "Written by `benchmarks/transfer_baselines.py`. Steps on the new member to a first solver confirmed",
        "on 100 fresh episodes: own = the algorithm's env steps; charged = own + the referee's 10-episode",
        "checkpoint episodes before the confirmation (confirmation episodes not counted). — = not solved",
        "within the budget.",
        "",
        "| member | algo | solved | median own | median charged | per seed own / charged | budget |",
        "|---|---|---|---|---|---|---|",
    ]
    keys = sorted({(r["member"], r["algo"]) for r in results}, key=lambda k: (k[0], ALGOS.index(k[1])))
    for member, algo in keys:
        mine = sorted(
            (r for r in results if (r["member"], r["algo"]) == (member, algo)), key=lambda r: r["seed"]
        )
        own = race._median([r["confirmed_env_steps"] for r in mine])
        charged = race._median([r["confirmed_charged_steps"] for r in mine])
        per = ", ".join(
            f"{r['seed']}: {steps(r['confirmed_env_steps'])} / {steps(r['confirmed_charged_steps'])}"
            for r in mine
        )
        solved = sum(r["confirmed_env_steps"] is not None for r in mine)
        budgets = ", ".join(sorted({str(r["budget"]) for r in mine}))
        cells = [member, algo, f"{solved}/{len(mine)}", steps(own), steps(charged), per, budgets]
        lines.append("| " + " | ".join(cells) + " |")
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def named_members() -> dict[str, tuple[str, dict[str, Any]]]:
    """Every family's training and held-out members: name -> (family env id, kwargs)."""
    members: dict[str, tuple[str, dict[str, Any]]] = {}
    for env_id, family in FAMILIES.items():
        for name, kwargs in {**family.training(), **family.heldout()}.items():
            assert name not in members, f"member name {name!r} in two families"
            members[name] = (env_id, kwargs)
    return members


def kwargs_task(text: str, env_id: str) -> tuple[str, str, dict[str, Any]]:
    """``--kwargs`` of family ``env_id``: (name, env id, kwargs); one clear line for bad input."""
    try:
        kwargs = json.loads(text)
        if not isinstance(kwargs, dict):
            raise ValueError("not a JSON object")
        check_kwargs(family_of(env_id), kwargs)
    except (ValueError, Rein2Error) as err:
        raise SystemExit(f"transfer_baselines: --kwargs {text!r}: {err}") from None
    digest = hashlib.sha1(json.dumps(kwargs, sort_keys=True).encode()).hexdigest()[:8]
    prefix = "" if env_id == CARTPOLE_FAMILY_ID else f"{env_id}-"  # CartPole's names stay as they were
    return f"{prefix}kwargs-{digest}", env_id, kwargs  # the kwargs themselves are in every result JSON


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    members = named_members()
    parser.add_argument("--member", nargs="+", default=[], choices=sorted(members), help="named members")
    parser.add_argument("--kwargs", default=None, help="a member given as JSON env kwargs instead")
    parser.add_argument(
        "--family", default=CARTPOLE_FAMILY_ID, choices=sorted(FAMILIES), help="--kwargs: the family env"
    )
    parser.add_argument("--algos", nargs="+", default=ALGOS, choices=ALGOS)
    parser.add_argument("--seeds", "--seed", nargs="+", type=int, default=[17])
    parser.add_argument("--budget", type=int, default=50_000, help="env steps per run on the new member")
    parser.add_argument("--every", type=int, default=500, help="env steps between checkpoints")
    parser.add_argument("--dr-model", default=None, help="DR-PPO zip (default: one_agent's, seed %% 3)")
    parser.add_argument("--out", default="benchmarks/results/transfer_baselines/")
    args = parser.parse_args(argv)
    tasks = [(name, *members[name]) for name in args.member]
    if args.kwargs:
        tasks.append(kwargs_task(args.kwargs, args.family))
    if not tasks:
        parser.error("give --member and/or --kwargs")
    out = Path(args.out)
    for name, env_id, kwargs in tasks:
        for algo in args.algos:
            for seed in args.seeds:
                stem = out / name / f"{algo}_seed{seed}.json"
                if stem.exists() and json.loads(stem.read_text())["budget"] >= args.budget:
                    print(f"{name} {algo} seed {seed}: finished, skipped", flush=True)
                    continue
                r = race_member(algo, name, kwargs, seed, args.budget, args.every, out, args.dr_model, env_id)
                print(
                    f"{name} {algo} seed {seed}: confirmed own {r['confirmed_env_steps']}, charged "
                    f"{r['confirmed_charged_steps']}, {r['env_steps_used']} steps, {r['wall_seconds']} s",
                    flush=True,
                )
                write_report(out)
    print(f"report: {write_report(out)}")


if __name__ == "__main__":
    main()
