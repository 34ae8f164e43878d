"""The race on new tasks as one picture: the share of held-out pairs with a confirmed solver by step x.

    python benchmarks/transfer_race_plot.py --out docs/img/transfer_race.png
    python benchmarks/transfer_race_plot.py --held benchmarks/results/transfer_acrobot_heldout \\
        --adapt-tag k200_sm0.5_scr2_b20000_fb_cut --out docs/img/transfer_acrobot_race.png

Reads what the ``transfer-paired`` study function reads (the same committed per-pair files and the same step
conventions: the factory's steps charged, the baselines' own). One curve per contestant: the
fraction of the member x seed pairs on which it confirmed a solver within x inner steps of the new
task, up to the budget (nothing past the budget is read). A solve at 0 steps (DR-PPO zero-shot) is
drawn at the first tick. The dotted line is the 2 000-step target of the cheap adaptation.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from rein2_tiers.experiments.paired import ADAPT, HELD, TARGET, Pairs, load, within_target

SHOWN = {  # contestant -> label, in drawing order; the factory's charged, the baselines' own steps
    "probe_top_adapt": "probe top + adaptation",
    "probe_top": "probe top (zero-shot, repair)",
    "untrained_top_adapt": "untrained top + adaptation",
    "two_tier": "two-tier REIN-2",
    "drppo_zero": "DR-PPO zero-shot",
    "drppo_ft": "DR-PPO fine-tuned",
    "ars": "ARS",
    "ppo": "PPO",
    "a2c": "A2C",
    "dqn": "DQN",
}
FIRST = 10  # the x axis starts here (log scale); 0-step solves are drawn at it


def solved_share(steps: Sequence[int | None], grid: np.ndarray) -> np.ndarray:
    """Fraction of the pairs solved within each grid point (unsolved pairs never count)."""
    done = np.array([s for s in steps if s is not None], dtype=float)
    return np.array([(done <= x).sum() for x in grid]) / max(len(steps), 1)


def contestants(factory: Pairs, base: Pairs) -> dict[str, list[int | None]]:
    """Each shown contestant's steps per pair: the factory's charged, the baselines' own."""
    side = {**factory, **{k: v for k, v in base.items() if not k.endswith(":charged")}}
    return {name: list(side[name].values()) for name in SHOWN if name in side}


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--held", type=Path, default=HELD, help="the held-out study folder")
    parser.add_argument("--adapt-tag", default=ADAPT, help=f"the adaptation folder (default {ADAPT})")
    parser.add_argument("--out", type=Path, default=Path("docs/img/transfer_race.png"))
    args = parser.parse_args(argv)
    held = args.held
    factory, base, budget, env_id = load(
        held / "race", held / "race_adapt", held / "baselines", args.adapt_tag
    )
    fig, ax = plt.subplots(figsize=(10, 4.5))
    grid = np.unique(np.append(np.geomspace(FIRST, budget, 400).round(), TARGET))
    for i, (name, steps) in enumerate(contestants(factory, base).items()):
        hits = sum(map(within_target, steps))
        ax.step(
            grid,
            solved_share(steps, grid),
            where="post",
            lw=2.2 if i == 0 else 1.3,
            ls="-" if name in factory else "--",
            label=f"{SHOWN[name]} ({hits}/{len(steps)} by {TARGET:,})",
        )
    ax.axvline(TARGET, color="grey", ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_xlim(FIRST, budget)
    ax.set_ylim(0, 1)
    ax.set_xlabel("inner-env steps on the new task (factory: charged; baselines: own)")
    ax.set_ylabel("share of held-out pairs with a confirmed solver")
    ax.set_title(f"{env_id}: held-out members x seeds, budget {budget:,}")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
