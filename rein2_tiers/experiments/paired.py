"""The race on new tasks, PAIRED: the factory and the baselines on the same held-out member x seed.

The study function ``transfer-paired`` (the ``report`` of ``transfer_heldout_baselines.yaml`` and
``transfer_acrobot_baselines.yaml``; ``held: benchmarks/results/transfer_acrobot_heldout`` for Acrobot).

Reads the committed per-pair JSON files of the three sides of the held-out race (budget 20 000 on
the new task, seeds 10-15, the 8 held-out members of a family; ``held`` is the folder holding
them as ``race/``, ``race_adapt/``, ``baselines/`` and the probe tops' ``probe/``, CartPole's
``transfer_heldout`` by default; any of the four can be given apart):

* ``race`` (study function ``transfer-race``): probe / descriptor tops, untrained top, two-tier;
* ``adapt`` (study function ``transfer-adapt``): the probe and the untrained top + adaptation;
* ``baselines`` (study function ``race``): DR-PPO zero-shot and fine-tuned, ARS, PPO, A2C, DQN.

Steps: the factory's are charged (probe and every screening episode); a baseline's are given twice,
``own`` (its env steps only, the race's convention: the count most favourable to it) and ``charged``
(own + every 10-episode referee checkpoint before the confirmation). A solve past the budget is
unsolved (nothing past the budget is read). Mean / median: unsolved counted at the budget. "Faster"
compares the top's charged steps (the probe top + adaptation, or ``lead``'s) with the baseline's
own steps, unsolved slower than any solve, both unsolved a tie. Only pairs present on both sides are
compared.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict

from rein2_tiers.errors import Rein2Error
from rein2_tiers.evaluation.accounting import break_even as saved_and_tasks
from rein2_tiers.evaluation.accounting import capped

HELD = Path("benchmarks/results/transfer_heldout")
TARGET = 2_000
ADAPT = "k200_sm1_scr2_b20000_fb"
FACTORY = [
    "probe_top_adapt",
    "descriptor_top_adapt",
    "probe_top",
    "descriptor_top",
    "untrained_top_adapt",
    "untrained_top",
    "two_tier",
]
BASELINES = ["drppo_zero", "drppo_ft", "ars", "ppo", "a2c", "dqn"]
LEAD: Literal["probe_top_adapt", "descriptor_top_adapt"] = "probe_top_adapt"
CARTPOLE = "CartPoleFamily-v0"

Pairs = dict[str, dict[tuple[str, int], int | None]]  # contestant -> (member, seed) -> steps or None


def _within(steps: int | None, budget: int) -> int | None:
    return None if steps is None or steps > budget else int(steps)


def load(
    race: Path, adapt: Path, baselines: Path, tag: str = ADAPT, lead: str = LEAD
) -> tuple[Pairs, Pairs, int, str]:
    """(factory steps, baseline own steps, baseline charged steps keyed ``<algo>:charged``), budget,
    and the baselines' family env id (CartPole's results predate the field). ``tag``: the adaptation
    setting's folder under ``adapt`` (its untrained twin is ``untrained_<tag>``), read as contestant
    ``lead``."""
    factory: Pairs = {}
    base: Pairs = {}
    budgets = set()
    env_ids = set()
    for path in sorted(race.glob("*_seed*.json")):
        d = json.loads(path.read_text())
        budgets.add(d["budget"])
        for name, r in d["results"].items():
            factory.setdefault(name, {})[(d["name"], d["seed"])] = _within(r["steps"], d["budget"])
    for folder, name in ((tag, lead), (f"untrained_{tag}", "untrained_top_adapt")):
        for path in sorted((adapt / folder).glob("*_seed*.json")):
            d = json.loads(path.read_text())
            budgets.add(d["budget"])
            factory.setdefault(name, {})[(d["name"], d["seed"])] = _within(d["steps"], d["budget"])
    for path in sorted(baselines.glob("*/*_seed*.json")):
        r = json.loads(path.read_text())
        budgets.add(r["budget"])
        env_ids.add(r.get("env_id", CARTPOLE))
        key = (r["member"], r["seed"])
        base.setdefault(r["algo"], {})[key] = _within(r["confirmed_env_steps"], r["budget"])
        base.setdefault(f"{r['algo']}:charged", {})[key] = _within(r["confirmed_charged_steps"], r["budget"])
    if len(budgets) != 1:
        raise Rein2Error(
            f"transfer-paired: the three sides were run with different budgets {sorted(budgets)}"
        )
    if len(env_ids) > 1:
        raise Rein2Error(f"transfer-paired: baselines of several families {sorted(env_ids)} in {baselines}")
    return factory, base, budgets.pop(), env_ids.pop() if env_ids else CARTPOLE


def within_target(steps: int | None) -> bool:
    """A confirmed solver within the target (2 000 steps on the new task)."""
    return steps is not None and steps <= TARGET


def _stats(values: Sequence[int | None], budget: int) -> list[str]:
    n = len(values)
    within = sum(map(within_target, values))
    solved = sum(v is not None for v in values)
    counted = [capped(v, budget) for v in values]
    return [f"{within}/{n}", f"{solved}/{n}", f"{np.median(counted):,.0f}", f"{np.mean(counted):,.0f}"]


def totals_table(factory: Pairs, base: Pairs, budget: int) -> list[str]:
    lines = [
        f"| contestant | steps | pairs | solved <= {TARGET:,} | solved <= {budget:,} | median | mean |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in (n for n in FACTORY if n in factory):
        values = list(factory[name].values())
        lines.append("| " + " | ".join([name, "charged", str(len(values)), *_stats(values, budget)]) + " |")
    for algo in (a for a in BASELINES if a in base):
        for kind, key in (("own", algo), ("charged", f"{algo}:charged")):
            values = list(base[key].values())
            lines.append("| " + " | ".join([algo, kind, str(len(values)), *_stats(values, budget)]) + " |")
    return lines


def _faster(a: int | None, b: int | None) -> int:
    """+1 when a is faster than b, -1 when slower, 0 for a tie (unsolved is slower than any solve)."""
    x, y = (float("inf") if a is None else a), (float("inf") if b is None else b)
    return (x < y) - (x > y)


def per_seed_table(factory: Pairs, base: Pairs, name: str = LEAD) -> list[str]:
    """Per seed and baseline: members where the top (with its adaptation) is faster / tied / slower."""
    lead = factory.get(name, {})
    algos = [a for a in BASELINES if a in base]
    seeds = sorted({s for _, s in lead})
    lines = [
        f"| seed | {name} solved <= {TARGET:,} | " + " | ".join(f"vs {a}" for a in algos) + " |",
        "|---|---|" + "---|" * len(algos),
    ]
    overall = {a: [0, 0, 0] for a in algos}
    for seed in seeds:
        mine = {k: v for k, v in lead.items() if k[1] == seed}
        cells = [str(seed), f"{sum(map(within_target, mine.values()))}/{len(mine)}"]
        for algo in algos:
            signs = [_faster(v, base[algo][k]) for k, v in mine.items() if k in base[algo]]
            counts = [signs.count(1), signs.count(0), signs.count(-1)]
            overall[algo] = [o + c for o, c in zip(overall[algo], counts, strict=True)]
            cells.append("/".join(map(str, counts)) if signs else "—")
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("| all | | " + " | ".join("/".join(map(str, overall[a])) for a in algos) + " |")
    return lines


def slower_pairs(factory: Pairs, base: Pairs, name: str = LEAD) -> list[str]:
    """Every pair where a baseline (own steps) was faster than the top."""
    lead = factory.get(name, {})
    lines = []
    for algo in (a for a in BASELINES if a in base):
        rows = [
            f"{m} seed {s}: {_shown(lead[(m, s)])} vs {_shown(v)}"
            for (m, s), v in sorted(base[algo].items())
            if (m, s) in lead and _faster(lead[(m, s)], v) < 0
        ]
        if rows:
            lines.append(f"- {algo} faster than {name} ({len(rows)}): " + "; ".join(rows))
    return lines or [f"- no baseline was faster than {name} on any pair"]


def _shown(steps: int | None) -> str:
    return "unsolved" if steps is None else f"{steps:,}"


def break_even(factory: Pairs, base: Pairs, tops: Path, budget: int, name: str = LEAD) -> list[str]:
    """The compared top's pre-training cost / the steps it saves per new task against each baseline."""
    costs = [json.loads(p.read_text())["pretrain_inner_steps"] for p in sorted(tops.glob("seed*.json"))]
    lead = factory.get(name, {})
    if not costs or not lead:
        return []
    cost = float(np.mean(costs))
    lines = [f"Break-even: {name}'s pre-training {cost:,.0f} inner steps (mean over its {len(costs)} tops)."]
    for algo in (a for a in BASELINES if a in base):
        both = [k for k in lead if k in base[algo]]
        saved, tasks = saved_and_tasks(cost, [lead[k] for k in both], [base[algo][k] for k in both], budget)
        if saved <= 0:
            lines.append(f"- vs {algo} (own steps, {len(both)} pairs): saves nothing, never breaks even")
            continue
        lines.append(
            f"- vs {algo} (own steps, {len(both)} pairs): saves {saved:,.0f} steps per new task"
            f" -> breaks even after {tasks:,.0f} new tasks"
        )
    return lines


def target_5b(factory: Pairs, base: Pairs, name: str = LEAD) -> list[str]:
    """The paired target: a solver within 2 000 on the pair AND ahead of DR-PPO fine-tuned there."""
    lead, ft = factory.get(name, {}), base.get("drppo_ft", {})
    both = sorted(k for k in lead if k in ft)
    if not both:
        return ["No pair has both the probe top + adaptation and DR-PPO fine-tuned."]
    hit = [k for k in both if within_target(lead[k])]
    ahead = [k for k in hit if _faster(lead[k], ft[k]) > 0]
    ft_hit = sum(within_target(ft[k]) for k in both)
    share = 100 * len(ahead) / len(both)
    return [
        f"On the {len(both)} pairs with both: {name} confirmed a solver within {TARGET:,} on {len(hit)}"
        f" ({100 * len(hit) / len(both):.0f} %), and on {len(ahead)} of them ({share:.0f} %)"
        f" it was also ahead of DR-PPO fine-tuned on the same pair (own steps); DR-PPO fine-tuned solved"
        f" {ft_hit}/{len(both)} within {TARGET:,}. The paired target (>= 80 % of pairs): "
        + (
            f"not judged (DR-PPO fine-tuned ran on {len(both)} of the {len(lead)} pairs)."
            if len(both) < len(lead)
            else ("met." if len(ahead) >= 0.8 * len(both) else "missed.")
        )
    ]


class PairedArgs(BaseModel):
    """Where the three sides' results are, and where the paired table goes."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    held: Path = HELD
    race: Path | None = None
    adapt: Path | None = None
    baselines: Path | None = None
    tops: Path | None = None
    out: Path | None = None
    adapt_tag: str = ADAPT
    lead: Literal["probe_top_adapt", "descriptor_top_adapt"] = LEAD


def run_paired(args: PairedArgs) -> Path:
    """Write the paired tables (``out``, default ``held/paired.md``); the path written."""
    lead = args.lead
    held = args.held
    factory, base, budget, env_id = load(
        args.race or held / "race",
        args.adapt or held / "race_adapt",
        args.baselines or held / "baselines",
        args.adapt_tag,
        lead,
    )
    steps = next(p for p in (__doc__ or "").split("\n\n") if p.startswith("Steps:"))
    title = "# The race on new tasks, paired (held-out members x seeds)"
    if env_id != CARTPOLE:
        title = f"# The race on new tasks on {env_id}, paired (held-out members x seeds)"
    lines = [
        title,
        "",
        f"Written by the study function `transfer-paired` ({args.model_dump(exclude_defaults=True)}). "
        + " ".join(steps.split()),
        "",
        *totals_table(factory, base, budget),
        "",
        f"Per seed: members where {lead} is faster / tied / slower than each baseline (own steps).",
        "",
        *per_seed_table(factory, base, lead),
        "",
        f"Pairs where a baseline was faster ({lead}'s charged steps vs the baseline's own):",
        "",
        *slower_pairs(factory, base, lead),
        "",
        *target_5b(factory, base, lead),
        "",
        *break_even(factory, base, args.tops or held / "probe", budget, lead),
    ]
    out = args.out or held / "paired.md"
    out.write_text("\n".join(lines) + "\n")
    return out
