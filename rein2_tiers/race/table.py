"""The race's table: per task and contestant, solved seeds and the median steps of each accounting."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from rein2_tiers.evaluation.accounting import median_steps

COLUMNS = ("contestant", "solved", "confirmed", "charged", "all-in", "per seed confirmed", "wall s")


def steps_text(value: float | None) -> str:
    return "—" if value is None else f"{value / 1000:.1f}k"


def table(results: Sequence[dict[str, Any]]) -> str:
    """A plain-text table per task (medians: an unsolved seed counts as slower than any solved one)."""
    blocks = []
    for env in dict.fromkeys(r["env"] for r in results):
        rows = [r for r in results if r["env"] == env]
        first = rows[0]
        lines = [
            f"{env} (threshold {first['threshold']:g}, budget {first['budget']},"
            f" checks every {first['every']})"
        ]
        cells = [list(COLUMNS)]
        for algo in dict.fromkeys(r["algo"] for r in rows):
            mine = sorted((r for r in rows if r["algo"] == algo), key=lambda r: r["seed"])
            per = ", ".join(f"{r['seed']}: {steps_text(r['confirmed_env_steps'])}" for r in mine)
            medians = [
                steps_text(median_steps([r[key] for r in mine]))
                for key in ("confirmed_env_steps", "confirmed_charged_steps", "all_in_env_steps")
            ]
            solved = sum(r["confirmed_env_steps"] is not None for r in mine)
            wall = sum(r["wall_seconds"] for r in mine)
            cells.append([algo, f"{solved}/{len(mine)}", *medians, per, f"{wall:.0f}"])
        widths = [max(len(row[i]) for row in cells) for i in range(len(COLUMNS))]
        lines += ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in cells]
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)
