"""The race on a new task, factory side: inner-env steps on it to a first agent confirmed a solver.

A solver scores >= the leaf env's ``reward_threshold`` (CartPole 475, Acrobot -100) on 100 fresh
episodes. The family is the probe config's template leaf's (``rein2_tiers.transfer.families``).
Contestants (``rein2_tiers.transfer.race``: zero-shot, then continuing as a two-tier REIN-2 run
on the task):

* ``probe_top`` / ``descriptor_top``: the trained conditioned tops (zips of the ``transfer-tops``
  study function: ``tops/<probe|descriptor>/models/seed<S>.zip``; ``descriptor_config: null``: no
  descriptor top). Their pre-training cost (inner steps) is recorded beside them.
* ``probe_top_adapt``: the probe top with the cheap adaptation (``rein2_tiers.transfer.adapt``:
  screened candidates from its own policy after a failed zero-shot agent, then the repair).
* ``untrained_top``: the probe top's config, its top fresh (seeded by the race's seed).
* ``two_tier``: REIN-2 from scratch: the same template with no context (``zeros``).

Charged: the probe, every screening episode of a continuing top. Not charged (counted): the
100-episode confirmations. The baselines on the same member and seed are ``rein2 race`` (study
function ``race``); ``transfer-paired`` pairs the two sides. The study function ``transfer-race``
(``benchmarks/studies/transfer_*_race.yaml``): every held-out member x seed, one JSON each.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch
from pydantic import BaseModel, ConfigDict, Field
from stable_baselines3 import PPO

from rein2_tiers.evaluation import make_backend
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import family, load_transfer, resolve
from rein2_tiers.transfer.race import race_top

STUDY = Path("benchmarks/results/transfer_heldout")
CONFIGS = Path("configs/transfer")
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
        # probe_top: the same top with the cheap adaptation (docs/record/transfer.md,
        # "The race on new tasks (CartPole), paired")
        if name == "probe_top":
            start = time.time()
            adapt = Adapt(fallback=True, cut=cut)
            result = race_adaptive(cfg, model, kwargs, seed, budget, backend, adapt).as_dict()
            result.update(pretrain_inner_steps=cost, seconds=round(time.time() - start, 1))
            out["results"]["probe_top_adapt"] = result
    backend.close()
    return out


def study(
    seeds: Sequence[int],
    budget: int,
    out: Path,
    tops_dir: Path = STUDY,
    probe_config: Path = PROBE_CONFIG,
    descriptor_config: Path | None = DESCRIPTOR_CONFIG,
) -> None:
    """Every held-out member x seed; the tops trained with that seed (the ``transfer-tops`` study function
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


class NewTaskArgs(BaseModel):
    """The races' seeds and budget, the tops' folder and configs, where the races go."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    seeds: list[int] = Field(min_length=1)
    budget: int = Field(default=50_000, gt=0, description="inner steps per contestant")
    tops: Path = Field(default=STUDY, description="a transfer-tops results folder")
    probe_config: Path = PROBE_CONFIG
    descriptor_config: Path | None = DESCRIPTOR_CONFIG
    out: Path | None = Field(default=None, description="where the races go (default: tops/race)")


def run_new_task_study(args: NewTaskArgs) -> None:
    """Every held-out member x seed (finished races skipped)."""
    torch.set_num_threads(1)
    out = args.out or args.tops / "race"
    study(args.seeds, args.budget, out, args.tops, args.probe_config, args.descriptor_config)
