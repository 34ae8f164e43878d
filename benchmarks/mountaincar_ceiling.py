"""What a linear-argmax agent can score on MountainCar-v0, and what exploration noise costs it.

    python benchmarks/mountaincar_ceiling.py              # the ceiling in docs/record/table1.md
    python benchmarks/mountaincar_ceiling.py --verify 20  # first: the simulator against gymnasium

MountainCar is deterministic once its start position (uniform in [-0.6, -0.4], velocity 0) is
drawn, so an agent's expected score is its mean over a fine grid of starts: no sampling noise.
The linear formulation's inner agent is ``argmax(W obs + b)`` (SB3 DQN, ``net_arch: []``), written
by the meta-learner as ``weight = clip(action, -1, 1) * scale`` with ``scale_by_obs_bounds``.
Printed: the "push with the velocity" agent, the best agent of a grid over the right-or-left
boundary ``v + c1 x + c0 = 0``, and the mean score of agents drawn around both with Gaussian
noise (the meta-policy's exploration sigma, in action units).
"""

from __future__ import annotations

import argparse

from rein2_tiers.bench.mountaincar_ceiling import boundary_agent, ceiling, scores, verify

__all__ = ["boundary_agent", "main", "scores", "verify"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--starts", type=int, default=401, help="grid of start positions (default 401)")
    parser.add_argument("--action-scale", type=float, default=0.5, help="outer.action_scale of the config")
    parser.add_argument("--samples", type=int, default=300, help="agents drawn per sigma")
    parser.add_argument(
        "--verify", type=int, default=0, help="check the simulator against gymnasium on N episodes"
    )
    args = parser.parse_args()
    if args.verify:
        print(f"largest |simulator - gymnasium| return over {args.verify} episodes: {verify(args.verify)}")
        return
    print(ceiling(args.starts, args.action_scale, args.samples))


if __name__ == "__main__":
    main()
