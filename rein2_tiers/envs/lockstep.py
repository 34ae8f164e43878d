"""Every agent of the factory learning at every factory step (``train.schedule: simultaneous``).

Round-robin blocks let one agent learn while the others only act, so a middle meta-learner of a
three-tier factory learns from a quarter of the leaf evaluations its own subtree costs. Here each
agent runs its own SB3 ``learn()`` in a thread on a :class:`LockstepAgentEnv`; the factory steps
once every live agent has chosen its action. The threads are coroutines, not parallelism: a
token lets exactly one of them run at a time, always in the same order (agent order, then the
factory step), so the torch and numpy RNGs are drawn in a fixed order and a seed fixes the run.

Agents that do not learn (``train.frozen``) or whose ``learn()`` has ended act with their
deterministic policy.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from rein2_tiers.envs.factory import FactoryEnv

Policy = Callable[[np.ndarray], np.ndarray]


class LockstepAborted(Exception):
    """Raised in an agent's thread when another thread failed or the run was stopped."""


class Lockstep:
    """The token and the shared factory step of the agents in ``order``."""

    def __init__(self, factory: FactoryEnv, order: Sequence[str], policies: dict[str, Policy]) -> None:
        self.factory = factory
        self.order = list(order)
        self.policies = policies
        self.live = list(order)  # agents whose thread still runs learn()
        self._cond = threading.Condition()
        self._holder: str | None = self.live[0] if self.live else None
        self._actions: dict[str, np.ndarray] = {}
        self._result: tuple[dict, dict, dict, dict, dict] | None = None
        self.aborted = False

    # -- the token -----------------------------------------------------------------------
    def wait_turn(self, agent: str) -> None:
        """Block until ``agent`` holds the token."""
        with self._cond:
            while self._holder != agent and not self.aborted:
                self._cond.wait()
            if self.aborted:
                raise LockstepAborted

    def _pass_after(self, agent: str) -> None:
        """Hand the token on; after the last live agent, step the factory first."""
        later = self.live[self.live.index(agent) + 1 :]
        if later:
            self._give(later[0])
            return
        self._step_factory()
        self._give(self.live[0] if self.live else None)

    def _give(self, agent: str | None) -> None:
        with self._cond:
            self._holder = agent
            self._cond.notify_all()

    def abort(self) -> None:
        with self._cond:
            self.aborted = True
            self._cond.notify_all()

    def leave(self, agent: str) -> None:
        """``agent``'s thread is done (its ``learn()`` ended or failed): it acts by policy from now on.

        A thread ends while it holds the token (it runs only then), after its part of a step and
        before its next action, so the token moves on as if it had acted.
        """
        with self._cond:
            if agent not in self.live:
                return
            holds = self._holder == agent and not self.aborted
            later = self.live[self.live.index(agent) + 1 :]
            self.live.remove(agent)
            if holds and later:
                self._give(later[0])
            elif holds and self.live:  # it was the last to act: the others' actions are in
                self._step_factory()
                self._give(self.live[0])
            self._cond.notify_all()

    # -- one agent's step ------------------------------------------------------------------
    def submit(self, agent: str, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """``agent``'s action for this factory step; returns its part of the step once taken."""
        self._actions[agent] = np.asarray(action, dtype=np.float32)
        self._pass_after(agent)
        self.wait_turn(agent)
        assert self._result is not None
        obs, rewards, terms, truncs, infos = self._result
        info = dict(infos[agent])
        info["nodes"] = self._node_infos
        return obs[agent], float(rewards[agent]), bool(terms[agent]), bool(truncs[agent]), info

    def _step_factory(self) -> None:
        factory = self.factory
        if not factory.agents:
            factory.reset()
        actions = {
            a: self._actions[a] if a in self._actions else self.policies[a](factory.observe(a))
            for a in factory.agents
        }
        self._actions = {}
        self._result = factory.step(actions)
        self._node_infos = {
            node: {**factory.last_infos[node], "reward": factory.last_rewards[node]}
            for node in factory.outer_envs
        }


class LockstepAgentEnv(gym.Env[np.ndarray, np.ndarray]):
    """The factory as one agent sees it in lockstep; ``reset`` joins a running episode."""

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012  (gymnasium's is an instance variable)

    def __init__(self, lockstep: Lockstep, agent: str) -> None:
        self.lockstep, self.agent = lockstep, agent
        factory = lockstep.factory
        self.observation_space = factory.observation_space(agent)
        self.action_space = factory.action_space(agent)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        factory = self.lockstep.factory
        if not factory.agents:
            factory.reset(seed=seed)
        return factory.observe(self.agent).copy(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        return self.lockstep.submit(self.agent, action)


def run_in_lockstep(lockstep: Lockstep, learn: dict[str, Callable[[], None]]) -> None:
    """Run each live agent's ``learn()`` in its own thread, in lockstep; re-raise the first failure."""
    errors: list[BaseException] = []

    def body(agent: str) -> None:
        try:
            lockstep.wait_turn(agent)
            learn[agent]()
        except LockstepAborted:
            pass
        except BaseException as err:  # re-raised in the calling thread
            errors.append(err)
            lockstep.abort()
        finally:
            lockstep.leave(agent)

    threads = [
        threading.Thread(target=body, args=(a,), name=f"rein2-{a}", daemon=True) for a in lockstep.order
    ]
    for thread in threads:
        thread.start()
    try:
        for thread in threads:
            while thread.is_alive():
                thread.join(0.2)  # a timeout keeps the main thread responsive to signals
    except BaseException:
        lockstep.abort()
        for thread in threads:
            thread.join()
        raise
    if errors:
        raise errors[0]
