"""The probe top's race with the cheap adaptation phase (``rein2_tiers.transfer.adapt``).

For every held-out member x seed: the top trained with that seed (``tops/models/seed<S>.zip``)
races on the member (leaf and episodes seeded by S): zero-shot, then K candidates from its own
policy screened one episode at a time, then (``fallback``) the old repair. One JSON per race
under ``out/<tag>/`` (finished races are skipped), and a summary line per setting. The study
function ``transfer-adapt`` (``benchmarks/studies/transfer_*adapt*.yaml``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field
from stable_baselines3 import PPO

from rein2_tiers.errors import Rein2Error
from rein2_tiers.evaluation import make_backend
from rein2_tiers.evaluation.accounting import break_even as saved_and_tasks
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import family, load_transfer

CONFIG = Path("configs/transfer/factory_conditioned_probe.yaml")


def tag(adapt: Adapt, budget: int) -> str:
    """A directory name for one setting."""
    noise = f"abs{adapt.sigma_abs:g}" if adapt.sigma_abs is not None else f"sm{adapt.sigma_mult:g}"
    return (
        f"k{adapt.candidates}_{noise}_scr{adapt.screen_episodes}_b{budget}"
        + ("_fb" if adapt.fallback else "")
        + ("_cut" if adapt.cut else "")
    )


class AdaptArgs(BaseModel):
    """The tops (or ``untrained``), the races' seeds and members, the adaptation's setting, ``out``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    tops: Path | None = Field(default=None, description="a transfer-tops variant dir (models/seed<S>.zip)")
    config: Path = CONFIG
    untrained: bool = Field(default=False, description="a fresh top per race instead (the control)")
    seeds: list[int] = Field(min_length=1)
    members: list[str] | None = Field(default=None, description="held-out member names (default: all)")
    candidates: int = Field(default=200, gt=0, description="K")
    sigma_mult: float = Field(default=1.0, description="candidates' std = this x the policy's")
    sigma_abs: float | None = Field(default=None, description="instead: a constant std")
    screen: int = Field(default=2, gt=0, description="screening episodes a candidate must pass")
    fallback: bool = Field(default=False, description="after the candidates, the old repair")
    cut: bool = Field(default=False, description="stop screening episodes at the family's screen_cut")
    budget: int = Field(default=2000, gt=0)
    target: int = Field(default=2000, description="the summary's 'solved within' steps")
    out: Path
    against: Path | None = Field(default=None, description="a transfer-race dir: break-even vs it")


def run_adapt(args: AdaptArgs) -> None:
    """Every (seed, member) race of the setting under ``out/<tag>/``, then its summary."""
    torch.set_num_threads(1)
    adapt = Adapt(args.candidates, args.sigma_mult, args.sigma_abs, args.screen, args.fallback, args.cut)
    if args.tops is None and not args.untrained:
        raise Rein2Error("transfer-adapt: give tops (a folder) or untrained: true")
    out = args.out / (("untrained_" if args.untrained else "") + tag(adapt, args.budget))
    out.mkdir(parents=True, exist_ok=True)
    cfg = load_transfer(args.config)
    backend = make_backend("vector")
    members = family(cfg).heldout()  # the family of the config's template leaf
    names = args.members or list(members)
    rows: list[dict[str, Any]] = []
    for seed in args.seeds:
        model = None
        if not args.untrained:
            assert args.tops is not None
            model = PPO.load(args.tops / "models" / f"seed{seed}.zip", device="cpu")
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
    ours = [r["steps"] for r in rows]
    mine = float(np.mean([budget if s is None else min(s, budget) for s in ours]))
    lines = [f"pre-training {cost:,.0f} inner steps (mean over seeds {seeds}); mean steps here {mine:,.0f}"]
    for name in ("two_tier", "untrained_top"):
        theirs = []
        for r in rows:
            d = json.loads((race / f"{r['name']}_seed{r['seed']}.json").read_text())
            steps = d["results"][name]["steps"]
            theirs.append(d["budget"] if steps is None else min(steps, d["budget"]))
        saved, tasks = saved_and_tasks(cost, ours, theirs, budget)
        lines.append(
            f"  vs {name}: saves {saved:,.0f} steps per new task -> breaks even after {tasks:,.0f} tasks"
        )
    return "\n".join(lines)
