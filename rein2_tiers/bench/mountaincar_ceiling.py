"""What a linear-argmax agent can score on MountainCar-v0, and what exploration noise costs it.

``benchmarks/mountaincar_ceiling.py`` is the command (``--verify N``: the simulator against gymnasium).

MountainCar is deterministic once its start position (uniform in [-0.6, -0.4], velocity 0) is
drawn, so an agent's expected score is its mean over a fine grid of starts: no sampling noise.
The linear formulation's inner agent is ``argmax(W obs + b)`` (SB3 DQN, ``net_arch: []``), written
by the meta-learner as ``weight = clip(action, -1, 1) * scale`` with ``scale_by_obs_bounds``.
Printed: the "push with the velocity" agent, the best agent of a grid over the right-or-left
boundary ``v + c1 x + c0 = 0``, and the mean score of agents drawn around both with Gaussian
noise (the meta-policy's exploration sigma, in action units).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from rein2_tiers.inner.physics import mountain_car_step

HORIZON = 200  # MountainCar-v0's TimeLimit


def scores(weights: np.ndarray, bias: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Mean return over ``starts`` of each agent ``argmax(W [x, v] + b)``; W (n, 3, 2), b (n, 3).

    Steps every (agent, start) pair with the package's own ``mountain_car_step`` (the physics
    the vector backend uses, bit-identical to gymnasium's)."""
    x = np.tile(starts, (len(weights), 1))
    state = np.stack([x, np.zeros_like(x)]).reshape(2, -1)
    done = np.zeros(x.size, dtype=bool)
    steps = np.zeros(x.size)
    for _ in range(HORIZON):
        obs = np.moveaxis(state.reshape(2, *x.shape), 0, -1)  # (agents, starts, [x, v])
        q = np.einsum("nai,nmi->nma", weights, obs) + bias[:, None, :]
        state, _, terminated = mountain_car_step(state, q.argmax(-1).ravel())
        steps += ~done
        done |= terminated
        if done.all():
            break
    return -steps.reshape(x.shape).mean(axis=1)


def boundary_agent(c1: float, c0: float, k: float = 1.0, noop: float = -1.0) -> tuple[np.ndarray, np.ndarray]:
    """Right when ``v + c1 x + c0 > 0``, else left (``Q_right - Q_left`` is k times that); never the
    no-op, whose Q (``noop`` < 0) sits below the larger of the other two (>= 0)."""
    half = np.array([c1, 1.0]) * k / 2
    weights = np.stack([-half, np.zeros(2), half])
    bias = np.array([-c0 * k / 2, noop, c0 * k / 2])
    return weights, bias


def verify(n: int, seed: int = 0) -> float:
    """Largest |return difference| between the simulator and gymnasium's MountainCar-v0 over n episodes."""
    env = gym.make("MountainCar-v0")
    weights, bias = boundary_agent(-0.015, -0.007)
    worst = 0.0
    for i in range(n):
        obs, _ = env.reset(seed=seed + i)
        start, total, over = np.array([obs[0]], dtype=np.float64), 0.0, False
        while not over:
            obs, reward, terminated, truncated, _ = env.step(int(np.argmax(weights @ obs + bias)))
            total += float(reward)
            over = terminated or truncated
        worst = max(worst, abs(total - scores(weights[None], bias[None], start)[0]))
    env.close()
    return worst


def ceiling(n_starts: int = 401, action_scale: float = 0.5, samples: int = 300) -> str:
    """The printed table: the push-with-velocity agent, the best boundaries, noise around both."""
    starts = np.linspace(-0.6, -0.4, n_starts)
    out: list[str] = []
    push_w, push_b = boundary_agent(0.0, 0.0)
    out.append(
        f"push with the velocity (right iff v > 0): {scores(push_w[None], push_b[None], starts)[0]:.1f}"
    )

    grid = [(c1, c0) for c1 in np.linspace(-0.05, 0.05, 21) for c0 in np.linspace(-0.02, 0.02, 41)]
    agents = [boundary_agent(c1, c0) for c1, c0 in grid]
    found = scores(np.stack([a[0] for a in agents]), np.stack([a[1] for a in agents]), starts)
    order = np.argsort(found)[::-1]
    out.append("best boundaries v + c1 x + c0 (grid 21 x 41):")
    for i in order[:5]:
        out.append(f"  c1 {grid[i][0]:+.4f}  c0 {grid[i][1]:+.4f}: {found[i]:.1f}")
    c1, c0 = grid[order[0]]

    # In action units: weight = a * action_scale / half-width of its input (x: 0.9, v: 0.07; bias: 1).
    probe = gym.make("MountainCar-v0")
    space = probe.observation_space
    probe.close()
    assert isinstance(space, gym.spaces.Box)
    scale = action_scale / np.append((space.high - space.low) / 2, 1.0)
    k, noop = 2 * scale[1], -scale[2]  # velocity and no-op bias actions at the clip bound
    rng = np.random.default_rng(0)
    out.append(f"mean score of {samples} agents drawn N(mu, sigma^2) in action units (clipped to [-1, 1]):")
    out.append("  sigma | around the best boundary (solvers) | around push-with-velocity")
    for sigma in (0.003, 0.01, 0.03, 0.1, 0.3, 1.0):
        row = []
        for w, b in (boundary_agent(c1, c0, k, noop), boundary_agent(0.0, 0.0, k, noop)):
            mu = np.concatenate([w, b[:, None]], axis=1) / scale  # velocity entries at +-1
            draw = np.clip(mu + sigma * rng.standard_normal((samples, 3, 3)), -1, 1) * scale
            got = scores(draw[..., :2], draw[..., 2], starts[:: max(1, len(starts) // 100)])
            row.append(f"{got.mean():7.1f} ({np.mean(got >= -110):.2f})")
        out.append(f"  {sigma:5.3f} | {row[0]:>34} | {row[1]}")
    return "\n".join(out)
