"""Reproduce the shape of the paper's Table 1: mean generated-agent score at meta-step snapshots.

A front end to ``benchmarks/study.py``: the configs x seeds given here become a study (written to
``benchmarks/results/<name>/study.yaml``, so ``python benchmarks/study.py`` reruns or extends it),
trained in parallel and resumable. At each snapshot t it reports the mean score of the agents
generated in the window [t - w/2, t + w/2) (the generated agent, not the best so far), the inner-env
steps consumed by t, and the final 100-episode score of the prepared agent.

    python benchmarks/paper_table.py configs/cartpole_ppo_dqn.yaml --seeds 0 1 2 --snapshots 75 1000 2000
    python benchmarks/paper_table.py --quick      # CI: tiny CartPole budgets through the same study code

``--quick`` checks the study machinery end to end in well under a minute: seed 1 first runs a
shorter budget (an interrupted trial), then the whole study runs (seed 0 new, seed 1 resumed from
its checkpoint), then the same command again (both skipped); it asserts the files are written.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
import study as st  # sets the thread limits before numpy loads

QUICK_CONFIG = "configs/cartpole_ppo_dqn.yaml"


def _config_ref(path: str) -> str:
    """A config path as the study file should hold it: relative to the repo root when inside it."""
    p = Path(path).resolve()
    return str(p.relative_to(st.ROOT)) if p.is_relative_to(st.ROOT) else str(p)


def write_study(path: Path, name: str, trials: list[dict[str, Any]], description: str = "") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(
        yaml.safe_dump({"name": name, "description": description, "trials": trials}, sort_keys=False)
    )
    return path


def quick(results: Path, workers: int = 2, log: Any = print) -> None:
    """Tiny CartPole study: interrupted -> resumed -> skipped; raise AssertionError on a missing file."""
    name = "quick"
    group = {"config": QUICK_CONFIG, "seeds": [0, 1], "snapshots": [16, 32], "window": 16}
    short = write_study(results / "short.yaml", name, [{**group, "meta_steps": 16, "snapshots": [16]}])
    full = write_study(results / "quick.yaml", name, [{**group, "meta_steps": 32}], "paper_table --quick")
    # The interrupted trial trains in this process (torch is loaded already: no worker start-up).
    _, first = st.run_study(short, workers=0, only=["*-s1"], results=results, log=log)
    assert first == {"cartpole_ppo_dqn-base-s1": "ok"}, first
    _, second = st.run_study(full, workers=workers, results=results, log=log)
    assert set(second.values()) == {"ok"} and len(second) == 2, second
    out = results / name
    resumed = json.loads((out / "cartpole_ppo_dqn-base-s1.json").read_text())["resumed_from"]
    assert resumed == 16, f"seed 1 should resume after meta-step 16, not {resumed}"
    assert json.loads((out / "cartpole_ppo_dqn-base-s0.json").read_text())["resumed_from"] is None
    _, third = st.run_study(full, workers=workers, results=results, log=log)
    assert set(third.values()) == {"skipped"}, third
    for seed in (0, 1):
        trial = f"cartpole_ppo_dqn-base-s{seed}"
        summary = json.loads((out / f"{trial}.json").read_text())
        snaps = summary["leaves"]["inner"]["snapshots"]
        assert [s["meta_step"] for s in snaps] == [16, 32] and all(s["score"] is not None for s in snaps)
        assert summary["meta_steps"] >= 32 and summary["inner_steps"] > 0
        with open(out / f"{trial}.csv") as f:
            rows = list(csv.DictReader(f))
        assert 0 < len(rows) <= st.MAX_CSV_ROWS and set(rows[0]) >= {
            "meta_step",
            "inner_steps",
            "score",
            "best",
        }
        assert (out / "runs" / trial / "checkpoint").is_dir()
    report = (out / "report.md").read_text()
    assert "| base | 0, 1 |" in report and "Unfinished trials (0 of 2)" in report, report
    log(f"quick: OK ({out})")


def main() -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("configs", nargs="*")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--snapshots", type=int, nargs="+", default=[75, 1000, 2000])
    parser.add_argument("--window", type=int, default=50, help="meta-steps averaged around each snapshot")
    parser.add_argument("--meta-steps", type=int, default=None, help="default: the last snapshot")
    parser.add_argument("--name", default="paper_table", help="study name: benchmarks/results/<name>/")
    parser.add_argument("--results", default=None, help=f"parent of the study folder (default {st.RESULTS})")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ray", action="store_true")
    parser.add_argument("--address", default=None)
    parser.add_argument("--quick", action="store_true", help="CI check: a tiny study in a temporary folder")
    args = parser.parse_args()
    try:
        if args.quick:
            if args.results:
                quick(Path(args.results), args.workers)
            else:
                with tempfile.TemporaryDirectory() as tmp:
                    quick(Path(tmp), args.workers)
            return 0
        if not args.configs:
            parser.error("give configs, or --quick")
        results = Path(args.results) if args.results else st.RESULTS
        trials = [
            {
                "config": _config_ref(c),
                "seeds": args.seeds,
                "meta_steps": args.meta_steps or max(args.snapshots),
                "snapshots": args.snapshots,
                "window": args.window,
            }
            for c in args.configs
        ]
        path = write_study(results / args.name / "study.yaml", args.name, trials, "benchmarks/paper_table.py")
        _, outcome = st.run_study(
            path, workers=args.workers, ray=args.ray, address=args.address, results=results
        )
    except st.Rein2Error as err:
        print(f"paper_table: error: {err}", file=sys.stderr)
        return 2
    return 1 if any(v not in ("ok", "skipped") for v in outcome.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
