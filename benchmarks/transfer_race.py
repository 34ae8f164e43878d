"""The race on a new task: inner-env steps on it to a first agent confirmed a solver on 100 fresh episodes.

    python benchmarks/transfer_race.py --seed 17 --member '{"force_sign": -1, "length": 0.9}'
    python benchmarks/transfer_race.py --seed 17 --member mirror --budget 50000 --json out.json
    python benchmarks/transfer_race.py --study 10 11 12 13 14 15 --budget 20000   # the held-out study
    python benchmarks/transfer_race.py --probe-config configs/transfer/acrobot_conditioned_probe.yaml \
        --descriptor-config none --tops benchmarks/results/transfer_acrobot_heldout --seed 17 --member NAME

A solver scores >= the leaf env's ``reward_threshold`` (CartPole 475, Acrobot -100). The family is
the probe config's template leaf's (``rein2_tiers.transfer.families``). ``--member``: a member's
name or the family env's kwargs as JSON (CartPoleFamily-v0 by default). ``--seed`` seeds the
leaf, the evaluation and confirmation episodes and the tops' fresh parts. Contestants (factory side;
``rein2_tiers.transfer.race``: zero-shot, then continuing as a two-tier REIN-2 run on the task):

* ``probe_top`` / ``descriptor_top``: the trained conditioned tops (``--probe-top`` /
  ``--descriptor-top``: zips of ``benchmarks/transfer_study.py``; default the ``--tops`` study's
  top trained with seed 10; ``--descriptor-config none``: no descriptor top). Their pre-training
  cost (inner steps) is printed beside them.
* ``probe_top_adapt``: the probe top with the cheap adaptation (``rein2_tiers.transfer.adapt``:
  screened candidates from its own policy after a failed zero-shot agent, then the repair).
* ``untrained_top``: the probe top's config, its top fresh (seeded by ``--seed``).
* ``two_tier``: REIN-2 from scratch: the same template with no context (``zeros``).

Charged: the probe, every screening episode of a continuing top. Not charged (counted): the
100-episode confirmations. Baselines (``--baselines [ALGO ...]``, bare or left out: all;
``--no-baselines``: none): ``benchmarks/transfer_baselines.py`` on the same member and seed:
ARS, PPO, A2C, DQN from scratch (RL Zoo settings of ``benchmarks/race.py``) and the
domain-randomised PPO of ``benchmarks/one_agent.py`` zero-shot (``drppo_zero``) and fine-tuned
(``drppo_ft``); their column is ``confirmed_charged_steps`` (own env steps plus every 10-episode
checkpoint before the confirmation), the DR policy's pre-training beside it; on the probe config's
family (its members, threshold, RL Zoo settings of its base env and DR-PPO agents).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch
from stable_baselines3 import PPO

ROOT = Path(__file__).resolve().parents[1]

from rein2_tiers.errors import Rein2Error
from rein2_tiers.evaluation import make_backend
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import family, load_transfer, resolve
from rein2_tiers.transfer.race import race_top

STUDY = ROOT / "benchmarks" / "results" / "transfer_heldout"
CONFIGS = ROOT / "configs" / "transfer"
PROBE_CONFIG = CONFIGS / "factory_conditioned_probe.yaml"
DESCRIPTOR_CONFIG = CONFIGS / "factory_conditioned_descriptor.yaml"


def _top(path: Path) -> tuple[Any, int | None]:
    """A trained top and its pre-training cost (from the study's JSON beside the zip, if there)."""
    info = path.parent.parent / (path.stem + ".json")
    cost = json.loads(info.read_text())["pretrain_inner_steps"] if info.is_file() else None
    return PPO.load(path, device="cpu"), cost


def race(
    member: Any,
    seed: int,
    budget: int,
    probe_top: Path,
    descriptor_top: Path,
    probe_config: Path = PROBE_CONFIG,
    descriptor_config: Path | None = DESCRIPTOR_CONFIG,
    cut: bool = False,
) -> dict[str, Any]:
    """Every factory-side contestant on one new task; one result dict per contestant.

    ``cut``: the adaptation's screening episodes stop at the family's ``screen_cut`` (exact).

    The family (members, threshold) is ``probe_config``'s; ``descriptor_config`` None: no descriptor top.
    """
    probe_cfg = load_transfer(probe_config)
    kwargs = resolve(member, family(probe_cfg).env_id)
    backend = make_backend("vector")
    contestants: dict[str, tuple[Any, Any, int | None]] = {}
    for name, cfg_path, path in (
        ("probe_top", probe_config, probe_top),
        ("descriptor_top", descriptor_config, descriptor_top),
    ):
        if cfg_path is not None and path.is_file():
            model, cost = _top(path)
            contestants[name] = (load_transfer(cfg_path), model, cost)
    contestants["untrained_top"] = (probe_cfg, None, 0)
    contestants["two_tier"] = (probe_cfg.model_copy(update={"context": "zeros"}), None, 0)
    threshold = family(probe_cfg).threshold
    out: dict[str, Any] = {"member": kwargs, "seed": seed, "budget": budget, "threshold": threshold}
    out["results"] = {}
    for name, (cfg, model, cost) in contestants.items():
        start = time.time()
        result = race_top(cfg, model, kwargs, seed, budget, backend).as_dict()
        result.update(pretrain_inner_steps=cost, seconds=round(time.time() - start, 1))
        out["results"][name] = result
        if name == "probe_top":  # the same top with the cheap adaptation (docs/factory.md 5b)
            start = time.time()
            adapt = Adapt(fallback=True, cut=cut)
            result = race_adaptive(cfg, model, kwargs, seed, budget, backend, adapt).as_dict()
            result.update(pretrain_inner_steps=cost, seconds=round(time.time() - start, 1))
            out["results"]["probe_top_adapt"] = result
    backend.close()
    return out


def baseline(
    algo: str, member: Any, seed: int, budget: int, every: int, env_id: str = "CartPoleFamily-v0"
) -> dict[str, Any]:
    """One of C1's baselines on family ``env_id``'s member (``benchmarks/transfer_baselines.py``), in
    this table's terms."""
    import transfer_baselines

    name = member if isinstance(member, str) else "kwargs"
    r = transfer_baselines.race_member(
        algo, name, resolve(member, env_id), seed, budget, every, env_id=env_id
    )
    return {
        "steps": r["confirmed_charged_steps"],
        "own_env_steps": r["confirmed_env_steps"],
        "pretrain_inner_steps": r.get("dr_pretrain_steps"),
        "raw": r,
    }


def study(
    seeds: Sequence[int],
    budget: int,
    out: Path,
    tops_dir: Path = STUDY,
    probe_config: Path = PROBE_CONFIG,
    descriptor_config: Path | None = DESCRIPTOR_CONFIG,
) -> None:
    """Every held-out member x seed; the tops trained with that seed (``transfer_study.py``
    variants ``probe`` and ``descriptor`` under ``tops_dir``)."""
    out.mkdir(parents=True, exist_ok=True)
    for seed in seeds:
        for name in family(load_transfer(probe_config)).heldout():
            path = out / f"{name}_seed{seed}.json"
            if path.exists():
                continue
            probe_top, descriptor_top = (
                tops_dir / v / "models" / f"seed{seed}.zip" for v in ("probe", "descriptor")
            )
            result = race(name, seed, budget, probe_top, descriptor_top, probe_config, descriptor_config)
            result["name"] = name
            path.write_text(json.dumps(result, indent=1))
            steps = {k: r["steps"] for k, r in result["results"].items()}
            print(name, seed, steps, flush=True)


BASELINES = ["drppo_zero", "drppo_ft", "ars", "ppo", "a2c", "dqn"]  # transfer_baselines.ALGOS


class _AllIfBare(argparse.Action):
    """``--baselines`` with no names means all of them, as the option's default does (a bare
    ``nargs="*"`` option would otherwise parse to ``[]``, racing none)."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        setattr(namespace, self.dest, list(values) or list(BASELINES))


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, help="the new task's seed (one race)")
    parser.add_argument("--member", help="a member name or JSON kwargs (one race)")
    parser.add_argument(
        "--study",
        type=int,
        nargs="+",
        metavar="SEED",
        help="instead: every held-out member x these seeds, each with the tops trained with its seed, "
        "into --out (finished races are skipped)",
    )
    parser.add_argument("--out", type=Path, help="--study: where the races go (default: --tops/race)")
    parser.add_argument("--budget", type=int, default=50_000, help="inner steps per contestant")
    parser.add_argument("--tops", type=Path, default=STUDY, help="a transfer_study.py --out dir")
    parser.add_argument("--probe-top", type=Path, help="default: --tops/probe/models/seed10.zip")
    parser.add_argument("--descriptor-top", type=Path, help="default: --tops/descriptor/models/seed10.zip")
    parser.add_argument("--probe-config", type=Path, default=PROBE_CONFIG, help="the probe tops' config")
    parser.add_argument(
        "--descriptor-config", default=str(DESCRIPTOR_CONFIG), help="the descriptor top's config, or 'none'"
    )
    parser.add_argument("--json", type=Path, help="also write the results here")
    parser.add_argument(
        "--baselines",
        nargs="*",
        choices=BASELINES,
        default=BASELINES,
        action=_AllIfBare,
        metavar="ALGO",
        help=f"transfer_baselines algorithms to race too (given bare or left out: all of {BASELINES})",
    )
    parser.add_argument(
        "--no-baselines", dest="baselines", action="store_const", const=[], help="the factory side only"
    )
    parser.add_argument("--every", type=int, default=500, help="baselines: env steps between checkpoints")
    parser.add_argument(
        "--cut", action="store_true", help="one race: the adaptation's exact screening cut (Acrobot: 101)"
    )
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    desc_cfg = None if args.descriptor_config.lower() == "none" else Path(args.descriptor_config)
    if args.study:
        study(args.study, args.budget, args.out or args.tops / "race", args.tops, args.probe_config, desc_cfg)
        return
    if args.seed is None or args.member is None:
        parser.error("give --seed and --member (or --study SEED ...)")
    member = json.loads(args.member) if args.member.lstrip().startswith("{") else args.member
    probe_top = args.probe_top or args.tops / "probe" / "models" / "seed10.zip"
    descriptor_top = args.descriptor_top or args.tops / "descriptor" / "models" / "seed10.zip"
    try:
        out = race(
            member, args.seed, args.budget, probe_top, descriptor_top, args.probe_config, desc_cfg, args.cut
        )
    except Rein2Error as err:
        raise SystemExit(f"transfer_race: {err}") from None
    print(
        f"new task {json.dumps(out['member'])}, seed {args.seed}, budget {args.budget} inner steps, "
        f"solver >= {out['threshold']:g} on 100 fresh episodes"
    )
    print(f"{'contestant':<16} {'steps to solver':>16} {'how':>10} {'zero-shot':>10} {'pre-training':>13}")
    for name, r in out["results"].items():
        steps = "-" if r["steps"] is None else f"{r['steps']:,}"
        pre = "-" if r["pretrain_inner_steps"] is None else f"{r['pretrain_inner_steps']:,}"
        print(f"{name:<16} {steps:>16} {r['how']:>10} {r['zero_shot_score']:>10.1f} {pre:>13}")
    env_id = family(load_transfer(args.probe_config)).env_id
    for algo in args.baselines:
        r = baseline(algo, member, args.seed, args.budget, args.every, env_id)
        out["results"][algo] = r
        steps = "-" if r["steps"] is None or r["steps"] > args.budget else f"{r['steps']:,}"
        pre = "-" if r["pretrain_inner_steps"] is None else f"{r['pretrain_inner_steps']:,}"
        print(f"{algo:<16} {steps:>16} {'baseline':>10} {'':>10} {pre:>13}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
