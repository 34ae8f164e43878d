"""Markdown table of the exploration trials in this folder (one JSON per trial and seed).

Each JSON was written by ``explore.py`` beside this file: a config, dotted overrides and a seed
-> the mean generated-agent score in a 50-meta-step window around each snapshot, the prepared
agent's 100-episode score, wall time, and the error if the run died. Rerun one with the
command recorded in its ``command`` field (or rebuild it from ``config``/``overrides``/``seed``).

    python benchmarks/results/exploration/summarize.py > benchmarks/results/exploration/summary.md
"""

from __future__ import annotations

import collections
import json
from pathlib import Path

HERE = Path(__file__).parent


def main() -> None:
    groups: dict[str, list[dict]] = collections.defaultdict(list)
    for path in sorted(HERE.glob("*.json")):
        trial = json.loads(path.read_text())
        groups[trial["name"]].append(trial)
    snaps = sorted({int(s) for trials in groups.values() for t in trials for s in t["snapshots"]})
    head = " | ".join(f"score @ {s}" for s in snaps)
    print(f"| trial | overrides | seeds | {head} | prepared (100 ep.) | errors |")
    print("|---|---|---|" + "---|" * len(snaps) + "---|---|")
    for name, trials in groups.items():
        trials.sort(key=lambda t: t["seed"])
        cells = []
        for snap in map(str, snaps):
            values = [t["snapshots"][snap]["mean"] for t in trials if snap in t["snapshots"]]
            mean = f" (**{sum(values) / len(values):.0f}**)" if values else ""
            cells.append(" / ".join(f"{v:.0f}" for v in values) + mean)
        prepared = " / ".join(f"{t['prepared']['mean']:.0f}" if t["prepared"] else "died" for t in trials)
        overrides = ", ".join(f"`{k.split('.')[-1]}={v}`" for k, v in trials[0]["overrides"].items()) or "—"
        errors = "; ".join(sorted({t["error"].split(":")[0] for t in trials if t["error"]}))
        seeds = ",".join(str(t["seed"]) for t in trials)
        print(f"| {name} | {overrides} | {seeds} | " + " | ".join(cells) + f" | {prepared} | {errors} |")


if __name__ == "__main__":
    main()
