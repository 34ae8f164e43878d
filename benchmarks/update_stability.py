"""Did a run's generated agents collapse after converging, and how large were its meta-learner's updates?

    python benchmarks/update_stability.py benchmarks/results/cp_adam_silence [--only SUBSTR] [-o FILE]

Per trial of a study's results folder: the mean generated-agent score of every 250-meta-step block (from
the committed, downsampled trial CSV), the worst block after the first (a collapse shows there even when a
snapshot window misses it), and, when the run directory is still on disk (``runs/<trial>/sb3/*/progress.csv``,
not committed), the largest ``train/approx_kl`` of its SB3 updates and how many passed 1 and 10.
"""

from __future__ import annotations

import argparse
import csv
import statistics
from pathlib import Path

from rein2_tiers.study.format import read_columns

BLOCK = 250


def block_means(trial_csv: Path) -> list[float]:
    """Mean score per block of ``BLOCK`` meta-steps, in order."""
    blocks: dict[int, list[float]] = {}
    cols = read_columns(trial_csv)
    for step, score in zip(cols.get("meta_step", []), cols.get("score", []), strict=True):
        blocks.setdefault(int(step - 1) // BLOCK, []).append(float(score))
    return [statistics.fmean(blocks[b]) for b in sorted(blocks)]


def approx_kl(run_dir: Path) -> list[float]:
    """Every update's ``train/approx_kl`` in the run's SB3 logs ([] when the run directory is gone)."""
    values: list[float] = []
    for log in sorted(run_dir.glob("sb3/*/progress.csv")):
        with log.open() as f:
            values += [float(r["train/approx_kl"]) for r in csv.DictReader(f) if r.get("train/approx_kl")]
    return values


HEADER = [
    f"| trial | {BLOCK}-step block means | worst after the first | max approx_kl | updates > 1 | > 10 |",
    "|---|---|---|---|---|---|",
]


def rows(results: Path, only: str | None) -> list[str]:
    """One table row per trial of a results folder."""
    lines = []
    for trial_csv in sorted(results.glob("*.csv")):
        trial = trial_csv.stem
        if only and only not in trial:
            continue
        means = block_means(trial_csv)
        kl = approx_kl(results / "runs" / trial)
        worst = f"{min(means[1:]):.1f}" if len(means) > 1 else "-"
        kl_cells = ["-"] * 3
        if kl:
            kl_cells = [f"{max(kl):.2f}", str(sum(v > 1 for v in kl)), str(sum(v > 10 for v in kl))]
        blocks = ", ".join(f"{m:.0f}" for m in means)
        lines.append(f"| {trial} | {blocks} | {worst} | {' | '.join(kl_cells)} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, nargs="+", help="study results folders")
    parser.add_argument("--only", help="only trials whose id contains this")
    parser.add_argument("-o", "--out", type=Path, help="also write the table to this file")
    args = parser.parse_args()
    lines = HEADER + [line for folder in args.results for line in rows(folder, args.only)]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
