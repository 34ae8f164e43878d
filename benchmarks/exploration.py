"""The exploration trials of docs/record/table1.md: one config, dotted overrides and a seed per JSON.

The tuning-seed ablations were run with this before ``rein2 study`` existed; their JSONs, in
``benchmarks/results/exploration/``, record the command that made each (under this script's old
path, ``benchmarks/results/exploration/explore.py``: the arguments are the same). ``summarize``
rebuilds that folder's ``summary.md`` from the JSONs.

    python benchmarks/exploration.py run configs/cartpole_ppo_dqn.yaml --seed 0 \
        --steps 1000 --name cp-ppo-zeros --set hierarchy.nodes.0.outer.observation=zeros
    python benchmarks/exploration.py summarize > benchmarks/results/exploration/summary.md
"""

from __future__ import annotations

import argparse
import json
import sys

from rein2_tiers.bench.exploration import RESULTS, explore, summarize


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["summarize"]:
        print(summarize())
        return
    parser = argparse.ArgumentParser(prog="exploration.py run", description="one exploration trial")
    parser.add_argument("run", choices=["run"])
    parser.add_argument("config")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, required=True, help="meta-steps")
    parser.add_argument("--name", required=True, help="trial name; the file is NAME-sSEED.json")
    parser.add_argument("--set", nargs="*", default=[], metavar="PATH=VALUE", help="YAML-valued overrides")
    parser.add_argument("--snapshots", type=int, nargs="*", default=[75, 1000, 2500])
    parser.add_argument("--out", default=str(RESULTS))
    a = parser.parse_args(argv)
    command = "python benchmarks/exploration.py " + " ".join(argv)
    print(json.dumps(explore(a.config, a.seed, a.steps, a.name, a.set, a.snapshots, a.out, command)))


if __name__ == "__main__":
    main()
