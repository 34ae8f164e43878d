"""A thin entry point over ``rein2 study tune`` (docs/tuning.md), kept for the commands that name it.

    python benchmarks/tune.py benchmarks/searches/cartpole_ppo_linear.yaml --workers 2

is ``rein2 study tune`` with the same arguments. The searches that ``benchmarks/results/tune/*/`` hold
(``trials.jsonl``, ``report.md``) were made by the script this replaced (its own search space in code,
``--config --trials --meta-steps --obs-bounds``); it is ``git show b6012e5:benchmarks/tune.py``, and
``benchmarks/searches/*.yaml`` are its searches as search files.
"""

from __future__ import annotations

import sys

from rein2_tiers.cli import main

if __name__ == "__main__":
    sys.exit(main(["study", "tune", *sys.argv[1:]]))
