"""The probe top's race with the cheap adaptation phase (``rein2_tiers.transfer.adapt``).

For every held-out member x seed: the top trained with that seed (``--tops DIR/models/seed<S>.zip``)
races on the member (leaf and episodes seeded by S): zero-shot, then K candidates from its own
policy screened one episode at a time, then (``--fallback``) the old repair. One JSON per race
under ``--out/<tag>/`` (finished races are skipped), and a summary line per setting.

    # tuning (seeds 0-2 only; tops retrained with transfer_study.py and saved)
    python benchmarks/transfer_adapt.py --tops benchmarks/results/transfer_tune_c3/probe_linear \\
        --seeds 0 1 2 --sigma-mult 1 --screen 3 --budget 2000 --out benchmarks/results/transfer_adapt_tune
    # held-out seeds 10-15 (the committed tops)
    python benchmarks/transfer_adapt.py --tops benchmarks/results/transfer_heldout/probe \\
        --seeds 10 11 12 13 14 15 --budget 20000 --fallback \\
        --out benchmarks/results/transfer_heldout/race_adapt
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

import numpy as np
import torch
from stable_baselines3 import PPO

ROOT = Path(__file__).resolve().parents[1]

from rein2_tiers.evaluation import make_backend
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import family, load_transfer

CONFIG = ROOT / "configs" / "transfer" / "factory_conditioned_probe.yaml"


def tag(adapt: Adapt, budget: int) -> str:
    """A directory name for one setting."""
    noise = f"abs{adapt.sigma_abs:g}" if adapt.sigma_abs is not None else f"sm{adapt.sigma_mult:g}"
    return (
        f"k{adapt.candidates}_{noise}_scr{adapt.screen_episodes}_b{budget}"
        + ("_fb" if adapt.fallback else "")
        + ("_cut" if adapt.cut else "")
    )


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tops", type=Path, help="a transfer_study variant dir (models/seed<S>.zip)")
    parser.add_argument("--config", type=Path, default=CONFIG, help="the tops' transfer config")
    parser.add_argument("--untrained", action="store_true", help="a fresh top per race instead (the control)")
    parser.add_argument("--seeds", type=int, nargs="+", required=True)
    parser.add_argument("--members", nargs="+", help="held-out member names (default: all)")
    parser.add_argument("--candidates", type=int, default=200, help="K")
    parser.add_argument("--sigma-mult", type=float, default=1.0, help="candidates' std = this x the policy's")
    parser.add_argument("--sigma-abs", type=float, help="instead: a constant std (perturbations of the mean)")
    parser.add_argument("--screen", type=int, default=2, help="screening episodes a candidate must pass")
    parser.add_argument("--fallback", action="store_true", help="after the candidates, the old repair")
    parser.add_argument(
        "--cut", action="store_true", help="stop screening episodes at the family's screen_cut (exact)"
    )
    parser.add_argument("--budget", type=int, default=2000)
    parser.add_argument("--target", type=int, default=2000, help="the summary's 'solved within' steps")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument(
        "--against", type=Path, help="a transfer_race.py --study dir: break-even vs its contestants"
    )
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    adapt = Adapt(args.candidates, args.sigma_mult, args.sigma_abs, args.screen, args.fallback, args.cut)
    if args.tops is None and not args.untrained:
        parser.error("give --tops DIR or --untrained")
    out = args.out / (("untrained_" if args.untrained else "") + tag(adapt, args.budget))
    out.mkdir(parents=True, exist_ok=True)
    cfg = load_transfer(args.config)
    backend = make_backend("vector")
    members = family(cfg).heldout()  # the family of the config's template leaf
    names = args.members or list(members)
    rows: list[dict[str, Any]] = []
    for seed in args.seeds:
        model = None if args.untrained else PPO.load(args.tops / "models" / f"seed{seed}.zip", device="cpu")
        for name in names:
            path = out / f"{name}_seed{seed}.json"
            if not path.exists():
                start = time.time()
                r = race_adaptive(cfg, model, members[name], seed, args.budget, backend, adapt).as_dict()
                r.update(name=name, seed=seed, budget=args.budget, adapt=adapt.as_dict())
                r["seconds"] = round(time.time() - start, 1)
                path.write_text(json.dumps(r, indent=1))
            r = json.loads(path.read_text())
            rows.append(r)
            print(name, seed, r["steps"], r["how"], f"zero-shot {r['zero_shot_score']:.1f}", flush=True)
    backend.close()
    summary(tag(adapt, args.budget), rows, args.budget, args.target)
    if args.against and args.tops is not None:
        print(break_even(rows, args.against, args.tops, args.budget))


def summary(name: str, rows: Sequence[dict[str, Any]], budget: int, target: int = 2000) -> None:
    """Solved within ``target`` and the budget, how, median steps (unsolved = budget), confirmations."""
    steps = [r["steps"] for r in rows]
    within = sum(s is not None and s <= target for s in steps)
    solved = sum(s is not None for s in steps)
    how = {h: sum(r["how"] == h for r in rows) for h in ("zero-shot", "candidate", "continued")}
    median = float(np.median([budget if s is None else s for s in steps]))
    confirms = sum(len(r["confirmations"]) for r in rows)
    print(
        f"{name}: {len(rows)} races; solved <= {target}: {within}/{len(rows)}; "
        f"<= {budget}: {solved}/{len(rows)}; "
        f"how {how}; median steps {median:,.0f}; confirmations {confirms}",
        flush=True,
    )
    for seed in sorted({r["seed"] for r in rows}):
        mine = [budget if r["steps"] is None else r["steps"] for r in rows if r["seed"] == seed]
        print(f"  seed {seed}: mean steps {np.mean(mine):,.0f} (unsolved = budget) over {len(mine)} races")


def break_even(rows: Sequence[dict[str, Any]], race: Path, tops: Path, budget: int) -> str:
    """Pre-training cost / steps saved per new task against the race's two_tier and untrained_top."""
    seeds = sorted({r["seed"] for r in rows})
    cost = float(
        np.mean([json.loads((tops / f"seed{s}.json").read_text())["pretrain_inner_steps"] for s in seeds])
    )
    mine = float(np.mean([budget if r["steps"] is None else min(r["steps"], budget) for r in rows]))
    lines = [f"pre-training {cost:,.0f} inner steps (mean over seeds {seeds}); mean steps here {mine:,.0f}"]
    for name in ("two_tier", "untrained_top"):
        theirs = []
        for r in rows:
            d = json.loads((race / f"{r['name']}_seed{r['seed']}.json").read_text())
            steps = d["results"][name]["steps"]
            theirs.append(d["budget"] if steps is None else min(steps, d["budget"]))
        saved = float(np.mean(theirs)) - mine
        tasks = cost / saved if saved > 0 else float("inf")
        lines.append(
            f"  vs {name}: saves {saved:,.0f} steps per new task -> breaks even after {tasks:,.0f} tasks"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
