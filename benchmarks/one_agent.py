"""Is one agent enough for a task family? DR-PPO and CMA-ES trained on its training members, scored on all.

    python benchmarks/one_agent.py --family hard --methods drppo cmaes_linear --seeds 0 1 2 \\
        --ppo-steps 300000 --generations 100 --out benchmarks/results/one_agent/

The work is :mod:`rein2_tiers.experiments.one_agent` (its docstring says what runs and what is written).
"""

from __future__ import annotations

import argparse

from rein2_tiers.experiments.one_agent import OneAgentArgs, run_one_agent


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--family", nargs="+", default=["hard"], choices=["hard", "easy", "acrobot"])
    parser.add_argument("--methods", nargs="+", default=["drppo", "cmaes_linear"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--ppo-steps", type=int, default=300_000, help="drppo: env steps of training")
    parser.add_argument("--generations", type=int, default=100, help="cmaes_linear: CMA-ES generations")
    parser.add_argument("--fitness-episodes", type=int, default=5, help="cmaes_linear: episodes per member")
    parser.add_argument("--score-episodes", type=int, default=100, help="fresh episodes per member")
    parser.add_argument("--out", default="benchmarks/results/one_agent/")
    print(f"report: {run_one_agent(OneAgentArgs(**vars(parser.parse_args(argv))))}")


if __name__ == "__main__":
    main()
