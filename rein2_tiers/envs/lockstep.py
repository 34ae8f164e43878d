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
    """The token and the shared factory step of the agents in ``order``.

    An agent with ``outer.act_every: L`` chooses a new action every L factory steps and holds it
    in between (e.g. a top whose action stays fixed over a whole rollout of the middle nodes);
    its reward is then ``outer.hold_score`` of its rewards over those steps: their ``mean``, the
    ``last`` one, or the ``improvement`` (last minus first: rewards a parent whose write makes its
    children *learn*, not one whose first guess is good). An episode's end ends every hold.
    """

    def __init__(
        self,
        factory: FactoryEnv,
        order: Sequence[str],
        policies: dict[str, Policy],
        done: Callable[[], bool] = lambda: False,
    ) -> None:
        self.factory = factory
        self.done = done  # the run's target is reached: step no more, release every waiting agent
        self.order = list(order)
        self.policies = policies
        self.live = list(order)  # agents whose thread still runs learn()
        self.every = {a: factory.outer_envs[a].cfg.act_every for a in factory.possible_agents}
        self.rule = {a: factory.outer_envs[a].cfg.hold_score for a in factory.possible_agents}
        self._cond = threading.Condition()
        self._due = list(self.live)  # who chooses an action before the next factory step
        self._holder: str | None = self._due[0] if self._due else None
        self._held: dict[str, np.ndarray] = {}
        self._window: dict[str, list[float]] = {a: [] for a in self.order}
        self._since = dict.fromkeys(self.order, 0)
        self._out: dict[str, tuple[np.ndarray, float, bool, bool, dict[str, Any]]] = {}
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
        """Hand the token to the next agent due; after the last one, step the factory first."""
        later = self._due[self._due.index(agent) + 1 :] if agent in self._due else []
        if later:
            self._give(later[0])
            return
        if not self.live or self.done():
            self.abort()  # whoever still waits (e.g. mid-hold) ends with the run
            return
        self._advance()
        self._give(self._due[0])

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
            later = self._due[self._due.index(agent) + 1 :] if agent in self._due else []
            self.live.remove(agent)
            self._due = [a for a in self._due if a != agent]
            if holds and later:
                self._give(later[0])
            elif holds and self.live and self.done():
                self.abort()
            elif holds and self.live:  # it was the last due: the others' actions are in
                self._advance()
                self._give(self._due[0])
            self._cond.notify_all()

    # -- one agent's step ------------------------------------------------------------------
    def submit(self, agent: str, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """``agent``'s action, held for its next ``act_every`` factory steps; returns their outcome."""
        self._held[agent] = np.asarray(action, dtype=np.float32)
        self._window[agent], self._since[agent] = [], 0
        self._pass_after(agent)
        self.wait_turn(agent)
        return self._out.pop(agent)

    def _advance(self) -> None:
        """Step the factory until some live agent is due; prepare what each due agent receives."""
        factory = self.factory
        while True:
            if not factory.agents:
                factory.reset()
            actions = {
                a: self._held[a] if a in self.live else self.policies[a](factory.observe(a))
                for a in factory.agents
            }
            obs, rewards, terms, truncs, infos = factory.step(actions)
            nodes = factory.node_infos()
            due = []
            for a in self.live:
                self._window[a].append(float(rewards[a]))
                self._since[a] += 1
                if self._since[a] >= self.every[a] or terms[a] or truncs[a]:
                    due.append(a)
                    info = {**infos[a], "nodes": nodes}
                    reward = _held_reward(self._window[a], self.rule[a])
                    self._out[a] = (obs[a], reward, bool(terms[a]), bool(truncs[a]), info)
            if due:
                self._due = due
                return


def _held_reward(window: list[float], rule: str) -> float:
    if rule == "last":
        return window[-1]
    if rule == "improvement":
        return window[-1] - window[0]
    return float(np.mean(window))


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
