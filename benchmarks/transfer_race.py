"""The race on a new task: inner-env steps on it to a first agent confirmed >= 475 on 100 fresh episodes.

    python benchmarks/transfer_race.py --seed 17 --member '{"force_sign": -1, "length": 0.9}'
    python benchmarks/transfer_race.py --seed 17 --member mirror --budget 50000 --json out.json
    python benchmarks/transfer_race.py --study 10 11 12 13 14 15 --budget 20000   # the held-out study

``--member``: a hard-family member's name or CartPoleFamily-v0 kwargs as JSON. ``--seed`` seeds the
leaf, the evaluation and confirmation episodes and the tops' fresh parts. Contestants (factory side;
``rein2_tiers.transfer.race``: zero-shot, then continuing as a two-tier REIN-2 run on the task):

* ``probe_top`` / ``descriptor_top``: the trained conditioned tops (``--probe-top`` /
  ``--descriptor-top``: zips of ``benchmarks/transfer_study.py``; default the held-out study's
  top trained with seed 10). Their pre-training cost (inner steps) is printed beside them.
* ``probe_top_adapt``: the probe top with the cheap adaptation (``rein2_tiers.transfer.adapt``:
  screened candidates from its own policy after a failed zero-shot agent, then the repair).
* ``untrained_top``: the probe top's config, its top fresh (seeded by ``--seed``).
* ``two_tier``: REIN-2 from scratch: the same template with no context (``zeros``).

Charged: the probe, every screening episode of a continuing top. Not charged (counted): the
100-episode confirmations. Baselines (``--baselines``, default all): engineer C1's
``benchmarks/transfer_baselines.py`` on the same member and seed: ARS, PPO, A2C, DQN from scratch
(RL Zoo settings of ``benchmarks/race.py``) and the domain-randomised PPO of
``benchmarks/one_agent.py`` zero-shot (``drppo_zero``) and fine-tuned (``drppo_ft``); their column
is ``confirmed_charged_steps`` (own env steps plus every 10-episode checkpoint before the
confirmation), the DR policy's pre-training beside it.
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
from rein2_tiers.inner.family import hard_heldout_members
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import load_transfer, resolve
from rein2_tiers.transfer.race import race_top

STUDY = ROOT / "benchmarks" / "results" / "transfer_heldout"
CONFIGS = ROOT / "configs" / "transfer"


def _top(path: Path) -> tuple[Any, int | None]:
    """A trained top and its pre-training cost (from the study's JSON beside the zip, if there)."""
    info = path.parent.parent / (path.stem + ".json")
    cost = json.loads(info.read_text())["pretrain_inner_steps"] if info.is_file() else None
    return PPO.load(path, device="cpu"), cost


def race(member: Any, seed: int, budget: int, probe_top: Path, descriptor_top: Path) -> dict[str, Any]:
    """Every factory-side contestant on one new task; one result dict per contestant."""
    kwargs = resolve(member)
    backend = make_backend("vector")
    probe_cfg = load_transfer(CONFIGS / "factory_conditioned_probe.yaml")
    contestants: dict[str, tuple[Any, Any, int | None]] = {}
    for name, cfg_name, path in (
        ("probe_top", "probe", probe_top),
        ("descriptor_top", "descriptor", descriptor_top),
    ):
        if path.is_file():
            model, cost = _top(path)
            contestants[name] = (load_transfer(CONFIGS / f"factory_conditioned_{cfg_name}.yaml"), model, cost)
    contestants["untrained_top"] = (probe_cfg, None, 0)
    contestants["two_tier"] = (probe_cfg.model_copy(update={"context": "zeros"}), None, 0)
    out: dict[str, Any] = {"member": kwargs, "seed": seed, "budget": budget, "results": {}}
    for name, (cfg, model, cost) in contestants.items():
        start = time.time()
        result = race_top(cfg, model, kwargs, seed, budget, backend).as_dict()
        result.update(pretrain_inner_steps=cost, seconds=round(time.time() - start, 1))
        out["results"][name] = result
        if name == "probe_top":  # the same top with the cheap adaptation (docs/factory.md 5b)
            start = time.time()
            result = race_adaptive(cfg, model, kwargs, seed, budget, backend, Adapt(fallback=True)).as_dict()
            result.update(pretrain_inner_steps=cost, seconds=round(time.time() - start, 1))
            out["results"]["probe_top_adapt"] = result
    backend.close()
    return out


def baseline(algo: str, member: Any, seed: int, budget: int, every: int) -> dict[str, Any]:
    """One of C1's baselines on the member (``benchmarks/transfer_baselines.py``), in this table's terms."""
    import transfer_baselines

    name = member if isinstance(member, str) else "kwargs"
    r = transfer_baselines.race_member(algo, name, resolve(member), seed, budget, every)
    return {
        "steps": r["confirmed_charged_steps"],
        "own_env_steps": r["confirmed_env_steps"],
        "pretrain_inner_steps": r.get("dr_pretrain_steps"),
        "raw": r,
    }


def study(seeds: Sequence[int], budget: int, out: Path) -> None:
    """Every held-out member x seed; the tops trained with that seed (``transfer_study.py``)."""
    out.mkdir(parents=True, exist_ok=True)
    for seed in seeds:
        for name in hard_heldout_members():
            path = out / f"{name}_seed{seed}.json"
            if path.exists():
                continue
            tops = [STUDY / v / "models" / f"seed{seed}.zip" for v in ("probe", "descriptor")]
            result = race(name, seed, budget, *tops)
            result["name"] = name
            path.write_text(json.dumps(result, indent=1))
            steps = {k: r["steps"] for k, r in result["results"].items()}
            print(name, seed, steps, flush=True)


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
    parser.add_argument("--out", type=Path, default=STUDY / "race")
    parser.add_argument("--budget", type=int, default=50_000, help="inner steps per contestant")
    parser.add_argument("--probe-top", type=Path, default=STUDY / "probe" / "models" / "seed10.zip")
    parser.add_argument("--descriptor-top", type=Path, default=STUDY / "descriptor" / "models" / "seed10.zip")
    parser.add_argument("--json", type=Path, help="also write the results here")
    parser.add_argument(
        "--baselines",
        nargs="*",
        default=["drppo_zero", "drppo_ft", "ars", "ppo", "a2c", "dqn"],
        help="C1's transfer_baselines algorithms to race too (none: factory side only)",
    )
    parser.add_argument("--every", type=int, default=500, help="baselines: env steps between checkpoints")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    if args.study:
        study(args.study, args.budget, args.out)
        return
    if args.seed is None or args.member is None:
        parser.error("give --seed and --member (or --study SEED ...)")
    member = json.loads(args.member) if args.member.lstrip().startswith("{") else args.member
    try:
        out = race(member, args.seed, args.budget, args.probe_top, args.descriptor_top)
    except Rein2Error as err:
        raise SystemExit(f"transfer_race: {err}") from None
    print(f"new task {json.dumps(out['member'])}, seed {args.seed}, budget {args.budget} inner steps")
    print(f"{'contestant':<16} {'steps to solver':>16} {'how':>10} {'zero-shot':>10} {'pre-training':>13}")
    for name, r in out["results"].items():
        steps = "-" if r["steps"] is None else f"{r['steps']:,}"
        pre = "-" if r["pretrain_inner_steps"] is None else f"{r['pretrain_inner_steps']:,}"
        print(f"{name:<16} {steps:>16} {r['how']:>10} {r['zero_shot_score']:>10.1f} {pre:>13}")
    for algo in args.baselines:
        r = baseline(algo, member, args.seed, args.budget, args.every)
        out["results"][algo] = r
        steps = "-" if r["steps"] is None or r["steps"] > args.budget else f"{r['steps']:,}"
        pre = "-" if r["pretrain_inner_steps"] is None else f"{r['pretrain_inner_steps']:,}"
        print(f"{algo:<16} {steps:>16} {'baseline':>10} {'':>10} {pre:>13}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
