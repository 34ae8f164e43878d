"""benchmarks/mountaincar_ceiling.py: its batched rollouts give gymnasium's returns, episode for episode."""

import numpy as np
from conftest import bench_script

ceiling = bench_script("mountaincar_ceiling")


def test_simulator_matches_gymnasium() -> None:
    assert ceiling.verify(8) == 0.0


def test_boundary_agent_pushes_right_above_its_boundary() -> None:
    weights, bias = ceiling.boundary_agent(-0.015, -0.007)
    for x, v in [(-0.5, 0.01), (0.2, 0.0), (-1.0, -0.03)]:
        right = v - 0.015 * x - 0.007 > 0
        assert int(np.argmax(weights @ np.array([x, v]) + bias)) == (2 if right else 0)
