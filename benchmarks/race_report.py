"""The race's report: ``report.md`` rebuilt from every per-run JSON under ``--out`` (``race.py``)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from race_referee import THRESHOLD
from race_rein2 import REIN2
from race_zoo import BASELINES

ALGOS = [*BASELINES, *REIN2]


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
