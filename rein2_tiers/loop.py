"""The training loop behind ``rein2_tiers.train()``, in the shape of SB3's ``learn()``.

``run_training()`` reads like SB3's ``learn()``: build the live hierarchy, then for each block of the
schedule run that node's own SB3 ``learn()`` (a :class:`~rein2_tiers.training.recorder.Recorder`
callback records every meta-step), checkpoint on the boundaries, and export the prepared agents.

Schedule (round-robin blocks): the learning nodes take turns; the node whose turn it is runs
``model.learn`` for one block while the others act with their current deterministic policies.
Blocks end on checkpoint boundaries, rounded up to whole rollouts for on-policy algorithms.
A single-agent hierarchy (the paper's two tiers) trains directly on its ``OuterEnv`` (or its
``OuterVecEnv`` copies) with one ``learn()`` for the whole run, checkpointing from a callback
at rollout starts. The run stops at exactly ``train.meta_steps`` (up to the ``n_envs`` copies
of one SB3 step).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from rein2_tiers.config import RunConfig
from rein2_tiers.envs.agent import AgentEnv
from rein2_tiers.envs.factory import FactoryEnv
from rein2_tiers.envs.lockstep import Lockstep, LockstepAgentEnv, run_in_lockstep
from rein2_tiers.errors import ConfigError
from rein2_tiers.evaluation import Backend, screened
from rein2_tiers.evaluation import stop as evaluation_stop
from rein2_tiers.hierarchy import build_graph, is_leaf, learning_nodes, leaves
from rein2_tiers.inner.batch import lowest_return
from rein2_tiers.learners.divergence import divergence_as_error
from rein2_tiers.resume import log_files, restore_run, save_run_checkpoint
from rein2_tiers.run_context import RunContext
from rein2_tiers.rundir import file_event
from rein2_tiers.training.checkpoint import Checkpoints
from rein2_tiers.training.export import NodeResult, RunResult, export_prepared
from rein2_tiers.training.recorder import (
    ConsoleProgress,
    MetaStepCSV,
    MetaStepLog,
    Recorder,
    StopWith,
    UserCallbacks,
    csv_columns,
    sb3_logger,
)
from rein2_tiers.training.state import StopSignals, restore_pending_log, set_global_rng_state
from rein2_tiers.training.tracker import BestTracker
from rein2_tiers.wiring import System, build_system, derived_seed

Callbacks = Mapping[str, BaseCallback | Sequence[BaseCallback]]
REWARD_WINDOW = 50
"""Meta-steps averaged for a node's ``reward_start`` / ``reward_end``."""


def run_training(
    cfg: RunConfig,
    run_dir: Path,
    *,
    resume: bool = False,
    backend: Backend | None = None,
    callbacks: Callbacks | None = None,
    summary_every: float = 0.0,
    on_built: Callable[[], None] | None = None,
    on_restored: Callable[[], None] | None = None,
) -> RunResult:
    """Train every learning node in ``run_dir`` (made and locked by the caller); export the agents.

    Args:
        cfg: the validated run config.
        run_dir: the run directory; with ``resume``, it holds the checkpoint to continue from.
        resume: continue from ``run_dir/checkpoint``.
        backend: an evaluation backend instance (default: the one the config names).
        callbacks: per node id, SB3 callbacks passed to that node's every ``learn()`` call.
        summary_every: print a one-line summary every this many seconds (0: never).
        on_built: called once every learner is built, before anything is trained.
        on_restored: called once the checkpoint is restored (a refused one changes nothing).
    """
    if resume and cfg.train.schedule == "simultaneous" and len(learning_nodes(build_graph(cfg))) > 1:
        raise ConfigError(
            "train.schedule", "simultaneous runs take no mid-run checkpoints, so they cannot resume"
        )
    system = build_system(cfg, backend, live_children=True, prefetch=True)
    if on_built is not None:
        on_built()
    ctx: RunContext | None = None
    try:
        agents = learning_nodes(system.graph)
        _check_callbacks(callbacks or {}, agents)
        models = {a: system.learners[a].model for a in agents}
        factory = system.factory() if len(agents) > 1 else None
        envs = {a: _training_env(system, factory, a, models) for a in agents}
        trackers = {leaf: _tracker(system, leaf) for leaf in leaves(system.graph)}
        ctx = RunContext(run_dir, system, factory, trackers, models)
        restored = restore_run(ctx) if resume else None
        if restored is not None and on_restored is not None:
            on_restored()
        log = ctx.log = _open_log(ctx, restored)
        log.stop_at = cfg.train.meta_steps
        progress = ConsoleProgress(
            cfg.train.meta_steps, log.meta_steps, bar=cfg.train.progress_bar, every=summary_every
        )
        log.on_row = progress
        ctx.turn = int(restored["state"].get("turn", 0)) if restored else 0
        stop = StopSignals.active()  # train() holds it from the start of the run
        checkpoints = Checkpoints(
            cfg.train.checkpoint_every,
            log,
            # Not a closure over a loop variable: save_run_checkpoint reads ctx.turn when it is
            # called, and RoundRobin advances ctx.turn before every block-end checkpoint.
            partial(save_run_checkpoint, ctx),
            stop=stop,
            in_rollouts=factory is None,  # the factory's safe points are its block ends
            run_dir=str(run_dir),
        )
        users = {a: UserCallbacks(_as_list((callbacks or {}).get(a))) for a in agents}
        per_node = {a: CallbackList([Recorder(a, log), checkpoints, users[a]]) for a in agents}
        if restored is not None and restored["state"].get("rng") is not None:
            set_global_rng_state(restored["state"]["rng"])  # last: nothing may draw after it
        trainers = [a for a in agents if a not in cfg.train.frozen]
        schedule: Simultaneous | RoundRobin
        if factory is not None and cfg.train.schedule == "simultaneous":
            schedule = Simultaneous(ctx, factory, trainers, callbacks or {})
        else:
            schedule = RoundRobin(ctx, trainers, envs, per_node, users, checkpoints, stop)
        try:
            schedule.run()
        finally:
            progress.close()
        return _finish(ctx)
    except BaseException:
        _close_logs(ctx)  # a stopped or failed run lets go of its CSVs before its lock is released
        raise
    finally:
        system.close()


def _close_logs(ctx: RunContext | None) -> None:
    """Close the meta-step log and every SB3 logger of a run that ends without its result."""
    if ctx is None:
        return
    if ctx.log is not None:
        ctx.log.close()
    for model in ctx.models.values():
        if getattr(model, "_custom_logger", False):
            model.logger.close()


@dataclass
class RoundRobin:
    """The learning nodes take turns, one ``learn()`` block each (one agent: one block, the whole run).

    Blocks end on checkpoint boundaries; ``ctx.turn`` counts the blocks run, so a resumed run
    continues with the next one.
    """

    ctx: RunContext
    trainers: list[str]
    envs: dict[str, VecEnv]
    per_node: dict[str, CallbackList]
    users: dict[str, UserCallbacks]
    checkpoints: Checkpoints
    stop: StopSignals

    def run(self) -> None:
        ctx, log, checkpoints = self.ctx, self.ctx.meta_log, self.checkpoints
        meta_steps = ctx.cfg.train.meta_steps
        with self.stop:
            while not log.done:
                agent = self.trainers[ctx.turn % len(self.trainers)]
                size = meta_steps - log.meta_steps  # one agent: one learn() for the whole run
                if len(ctx.models) > 1:  # round-robin blocks, each ending on a checkpoint boundary
                    size = min(size, ctx.cfg.train.block_steps, checkpoints.next - log.meta_steps)
                model = ctx.models[agent]
                if ctx.factory is not None:  # join the running factory episode (AgentEnv.reset)
                    model.set_env(self.envs[agent], force_reset=True)
                with divergence_as_error(agent, model):
                    model.learn(
                        _whole_rollouts(model, size),
                        callback=self.per_node[agent],
                        log_interval=1,
                        reset_num_timesteps=False,
                    )
                if len(ctx.models) > 1:
                    model.logger.dump(model.num_timesteps)  # this block's last train/* keys, not the next's
                ctx.turn += 1  # before the checkpoint: a resumed run starts with the next block
                if self.users[agent].stopped:  # the user's callback ended the run: finish it here
                    break
                checkpoints.maybe()
                checkpoints.stop_if_requested()
            checkpoints.final()
            if len(ctx.models) == 1:  # one learn(): its last train/* keys, dumped after the final
                _dump_pending(*ctx.models.values())  # checkpoint, so a run extended from it dumps them
            checkpoints.stop_if_requested()  # where a longer run does (and one resumed at its end, here)


@dataclass
class Simultaneous:
    """Every trainer learns at every factory step, each in its own ``learn()`` (see ``envs/lockstep``).

    The first trainer's :class:`Recorder` writes each factory step's row; the others only stop
    with it. Frozen agents act with their deterministic policy. No mid-run checkpoints.
    """

    ctx: RunContext
    factory: FactoryEnv
    trainers: list[str]
    callbacks: Callbacks

    def run(self) -> None:
        log, models, trainers, factory = self.ctx.meta_log, self.ctx.models, self.trainers, self.factory
        lockstep = Lockstep(
            factory, trainers, {a: _deterministic(m) for a, m in models.items()}, lambda: log.done
        )
        every = {a: factory.outer_envs[a].cfg.act_every for a in trainers}
        recorder = next((a for a in trainers if every[a] == 1), None)
        if recorder is None:
            raise ConfigError(
                "train.schedule", "simultaneous: at least one learning agent needs outer.act_every 1"
            )
        size = log.stop_at - log.meta_steps if log.stop_at is not None else 0
        learners: dict[str, Callable[[], None]] = {}
        for agent in trainers:
            model = models[agent]
            venv = DummyVecEnv([_lockstep_env(lockstep, agent)])
            model.set_env(venv, force_reset=True)
            venv.seed(self.ctx.cfg.seed)
            first: BaseCallback = Recorder(agent, log) if agent == recorder else StopWith(agent, log)
            callback = CallbackList([first, *_as_list(self.callbacks.get(agent))])

            def learn(
                model: BaseAlgorithm = model, agent: str = agent, callback: BaseCallback = callback
            ) -> None:
                with divergence_as_error(agent, model):
                    model.learn(
                        _whole_rollouts(model, size),
                        callback=callback,
                        log_interval=1,
                        reset_num_timesteps=False,
                    )
                model.logger.dump(model.num_timesteps)

            learners[agent] = learn
        run_in_lockstep(lockstep, learners)


def _dump_pending(model: BaseAlgorithm) -> None:
    """Write what ``model``'s SB3 logger holds undumped (nothing: no row, not an empty one)."""
    if model.logger.name_to_value:
        model.logger.dump(model.num_timesteps)


def _lockstep_env(lockstep: Lockstep, agent: str) -> Callable[[], LockstepAgentEnv]:
    return lambda: LockstepAgentEnv(lockstep, agent)


def _check_callbacks(callbacks: Callbacks, agents: list[str]) -> None:
    unknown = sorted(set(callbacks) - set(agents))
    if unknown:
        raise ConfigError("callbacks", f"{unknown} are not learning nodes; learning nodes: {agents}")


def _as_list(callbacks: BaseCallback | Sequence[BaseCallback] | None) -> list[BaseCallback]:
    if callbacks is None:
        return []
    return [callbacks] if isinstance(callbacks, BaseCallback) else list(callbacks)


def _training_env(
    system: System, factory: FactoryEnv | None, agent: str, models: dict[str, BaseAlgorithm]
) -> VecEnv:
    """What ``agent`` trains on: its own outer env (one agent) or its view of the factory."""
    model = models[agent]
    if factory is None:  # the model was built on its OuterEnv (or OuterVecEnv): train there
        venv = model.get_env()
        assert venv is not None  # SB3 types it Optional; build_model always gives one
    else:
        policies = {a: _deterministic(m) for a, m in models.items()}
        venv = DummyVecEnv([lambda: AgentEnv(factory, agent, policies)])
        model.set_env(venv)
    venv.seed(system.cfg.seed)
    return venv


def _deterministic(model: BaseAlgorithm) -> Any:
    return lambda obs: model.predict(obs, deterministic=True)[0]


def _tracker(system: System, leaf: str) -> BestTracker:
    env = system.graph.nodes[leaf]["config"].env
    screen = screened(env, system.cfg.evaluation)  # re-checks stop there too
    rng = np.random.default_rng(derived_seed(system.cfg.seed, "fresh", leaf))
    recheck = system.cfg.evaluation.recheck_episodes
    floor = lowest_return(screen.id, screen.kwargs)
    return BestTracker(leaf, screen, system.learners[leaf].spec, recheck, rng, floor=floor, final_env=env)


def _whole_rollouts(model: BaseAlgorithm, size: int) -> int:
    """``learn()`` always finishes a whole rollout: ask for that many steps."""
    if isinstance(model, OnPolicyAlgorithm):
        rollout = model.n_steps * model.n_envs
        size = math.ceil(size / rollout) * rollout
    return size


def _open_log(ctx: RunContext, restored: dict[str, Any] | None) -> MetaStepLog:
    """The meta-step log (fixed-column CSV + other formats) and every node's SB3 logger."""
    cfg, run_dir, system, trackers, models = ctx.cfg, ctx.run_dir, ctx.system, ctx.trackers, ctx.models
    texts = restored["logs"] if restored else {}
    step = restored["state"]["log"]["meta_steps"] if restored else 0
    files = log_files(run_dir, list(models))
    csv_file = MetaStepCSV(files["meta_steps.csv"], csv_columns(system.graph), texts.get("meta_steps.csv"))
    others: list[str] = [f for f in cfg.train.log_formats if f not in ("stdout", "csv")]
    logger = sb3_logger(run_dir / "meta_steps", others, None, step) if others else None
    log = MetaStepLog(system.graph, trackers, system.backend, csv_file, logger)
    if restored:
        log.load_state(restored["state"]["log"])
    for agent, model in models.items():
        formats: list[str] = list(cfg.train.log_formats)
        model.set_logger(
            sb3_logger(
                files[f"sb3_{agent}.csv"].parent, formats, texts.get(f"sb3_{agent}.csv"), model.num_timesteps
            )
        )
        if restored:  # what it had recorded but not yet dumped at the checkpoint
            restore_pending_log(model.logger, restored["state"].get("pending_logs", {}).get(agent))
    return log


# -- export -----------------------------------------------------------------------------
def _finish(ctx: RunContext) -> RunResult:
    """Export every leaf's best agent and the meta-learners; write ``result.json``."""
    cfg, run_dir, system, trackers, models = ctx.cfg, ctx.run_dir, ctx.system, ctx.trackers, ctx.models
    log = ctx.meta_log
    evaluation_stop.immediate("export")  # the checkpoint is final: a stop signal ends the export at once
    file_event("export")
    leaf_results = export_prepared(
        system.learners,
        system.backend,
        trackers,
        run_dir,
        cfg.evaluation.final_episodes,
        {leaf: system.graph.nodes[leaf]["config"].learner.kwargs for leaf in trackers},
    )
    for agent, model in models.items():
        model.save(run_dir / "models" / f"{agent}.zip")
    nodes = {}
    for node in system.graph.nodes:
        rewards = log.rewards.get(node, [])
        leaf = is_leaf(system.graph, node)
        nodes[node] = NodeResult(
            node,
            None if leaf or not rewards else float(np.mean(rewards[:REWARD_WINDOW])),
            None if leaf or not rewards else float(np.mean(rewards[-REWARD_WINDOW:])),
            trackers[node].best_score if leaf else (max(rewards) if rewards else None),
            log.node_steps[node],
        )
    result = RunResult(run_dir, log.meta_steps, log.inner_steps, log.elapsed(), leaf_results, nodes, models)
    result.write()
    log.close()
    return result
