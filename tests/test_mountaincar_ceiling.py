"""benchmarks/mountaincar_ceiling.py: its batched rollouts give gymnasium's returns, episode for episode."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import mountaincar_ceiling as ceiling


def test_simulator_matches_gymnasium() -> None:
    assert ceiling.verify(8) == 0.0


def test_boundary_agent_pushes_right_above_its_boundary() -> None:
    weights, bias = ceiling.boundary_agent(-0.015, -0.007)
    for x, v in [(-0.5, 0.01), (0.2, 0.0), (-1.0, -0.03)]:
        right = v - 0.015 * x - 0.007 > 0
        assert int(np.argmax(weights @ np.array([x, v]) + bias)) == (2 if right else 0)
