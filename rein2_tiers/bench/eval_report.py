"""The report of :mod:`.eval_throughput`: the markdown tables and one met / MISSED line per target."""

from __future__ import annotations

from collections.abc import Sequence

from rein2_tiers.bench.eval_bound import Cell

# -- report -------------------------------------------------------------------------------
COLUMNS = ("naive", "serial", "vector", "population", "ray")


def _k(rate: float | None) -> str:
    return "n/a" if rate is None else f"{rate / 1e3:,.0f}k" if rate < 1e7 else f"{rate / 1e6:,.1f}M"


def grid_table(cells: Sequence[Cell], have_ray: bool) -> str:
    head = "| env | net | N | P | " + " | ".join(COLUMNS) + " | bound | batched x naive | batched x bound |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for c in cells:
        rates = [
            _k(c.rates.get(col)) if col != "ray" or have_ray else "n/a (ray backend not available)"
            for col in COLUMNS
        ]
        if c.population == 1:
            rates[COLUMNS.index("population")] = "= vector"
        batched = c.steps / c.batch_s
        lines.append(
            f"| {c.env} | {list(c.net)} | {c.episodes} | {c.population} | "
            + " | ".join(rates)
            + f" | {_k(c.bound_rate)} | {batched / c.rates['naive']:.1f}x | {c.x_bound:.2f}x |"
        )
    return "\n".join(lines)


def targets(
    cells: Sequence[Cell], sync: dict[str, tuple[float, float]], mem: dict[str, float], total_s: float
) -> list[str]:
    """One line per target of the issue: met or missed, by how much."""
    lines = []
    vector = [c for c in cells if c.population == 1]
    pop = [c for c in cells if c.population > 1]
    worst = max(vector, key=lambda c: c.x_bound)
    lines.append(
        _verdict(
            f"vector <= 1.3x bound (worst: {worst.env} {list(worst.net)} N={worst.episodes}: "
            f"{worst.x_bound:.2f}x)",
            worst.x_bound <= 1.3,
        )
    )
    if pop:
        worst = max(pop, key=lambda c: c.x_bound)
        lines.append(
            _verdict(
                f"population <= 1.5x bound at P=64 (worst: {worst.env} {list(worst.net)} "
                f"N={worst.episodes}: {worst.x_bound:.2f}x)",
                worst.x_bound <= 1.5,
            )
        )
        big = [c for c in pop if c.net == (256, 256)]
        if big:
            low = min(big, key=lambda c: c.steps / c.batch_s / c.rates["naive"])
            x = low.steps / low.batch_s / low.rates["naive"]
            lines.append(
                _verdict(
                    f"population >= 50x naive, [256, 256] at P=64 (lowest: {low.env} "
                    f"N={low.episodes}: {x:.0f}x)",
                    x >= 50,
                )
            )
    for env_id in ("Acrobot-v1", "MountainCar-v0"):
        ratio = sync[env_id][1] / sync[env_id][0]
        lines.append(
            _verdict(
                f"{env_id} numpy vector env >= 10x SyncVectorEnv at 100 envs ({ratio:.1f}x)", ratio >= 10
            )
        )
    lines.append(
        _verdict(
            f"64 [256, 256] agents x 100 episodes < 1 GiB resident (peak {mem['peak_mib']:.0f} MiB)",
            mem["peak_mib"] < 1024,
        )
    )
    lines.append(_verdict(f"whole benchmark < 5 min ({total_s / 60:.1f} min)", total_s < 300))
    return lines


def _verdict(text: str, met: bool) -> str:
    return f"- {'met' if met else 'MISSED'}: {text}"


def report(
    cells: Sequence[Cell],
    sync: dict[str, tuple[float, float]],
    mem: dict[str, float],
    e2e: dict[str, dict[str, float]],
    have_ray: bool,
    total: float,
) -> str:
    out = [
        "## Inner-env steps/s (untrained DQN, one core per process)",
        "",
        grid_table(cells, have_ray),
        "",
        "batched = vector at P = 1, population at P = 64. naive, serial: per env x net (they step one "
        "episode at a time). x bound = batched time / (env-only time + bare forward time).",
        "",
        "## Vector envs at 100 envs, random actions (steps/s)",
        "",
        "| env | gymnasium SyncVectorEnv | numpy vector env | ratio |",
        "|---|---|---|---|",
    ]
    out += [f"| {e} | {_k(s)} | {_k(v)} | {v / s:.1f}x |" for e, (s, v) in sync.items()]
    out += [
        "",
        f"## Memory: 64 [256, 256] agents x 100 episodes, MountainCar: peak {mem['peak_mib']:.0f} MiB "
        f"resident ({mem['after_imports_mib']:.0f} MiB after importing rein2_tiers)",
        "",
        "## End to end: meta-steps/s (train(), 64 meta-steps)",
        "",
    ]
    labels = list(dict.fromkeys(label for row in e2e.values() for label in row))
    out += ["| config | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    out += [
        f"| {name} | " + " | ".join(f"{row.get(label, float('nan')):.1f}" for label in labels) + " |"
        for name, row in e2e.items()
    ]
    out += ["", "## Targets", "", *targets(cells, sync, mem, total)]
    return "\n".join(out)
