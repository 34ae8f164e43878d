"""The training loop: every learning node trains with its own SB3 algorithm, in turns.

Schedule (round-robin blocks): the agents of the factory take turns; the agent whose turn
it is runs ``model.learn`` for one block while the others act with their current
deterministic policies. A single-agent hierarchy (the paper's two tiers) is one agent
whose blocks simply follow each other. Blocks end on checkpoint boundaries.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.logger import CSVOutputFormat, Logger, TensorBoardOutputFormat, configure
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv
from torch.utils.tensorboard import SummaryWriter

from rein2_tiers.config.schema import RunConfig
from rein2_tiers.envs.children import LeafChild
from rein2_tiers.envs.factory import FactoryEnv
from rein2_tiers.envs.outer_vec import OuterVecEnv
from rein2_tiers.errors import CheckpointError
from rein2_tiers.evaluation import Backend
from rein2_tiers.hierarchy import leaves
from rein2_tiers.learners.divergence import divergence_as_error
from rein2_tiers.system import System, build_system, derived_seed
from rein2_tiers.training.agent_env import AgentEnv
from rein2_tiers.training.checkpoint import load_checkpoint, save_checkpoint
from rein2_tiers.training.export import RunResult, export_prepared
from rein2_tiers.training.tracker import BestTracker


def config_fingerprint(cfg: RunConfig) -> str:
    """What a checkpoint must match to be resumed: everything but the run length and logging."""
    data = cfg.model_dump(
        mode="json", exclude={"train": {"meta_steps", "out_dir", "log_formats", "progress_bar"}}
    )
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


class Trainer:
    """Trains one run in ``run_dir`` (created by the caller)."""

    def __init__(self, cfg: RunConfig, run_dir: Path, backend: Backend | None = None) -> None:
        self.cfg, self.run_dir = cfg, run_dir
        self.system: System = build_system(cfg, backend, live_children=True)
        self.factory = FactoryEnv(self.system)
        self.agents = self.factory.possible_agents
        self.models: dict[str, BaseAlgorithm] = {a: self.system.learners[a].model for a in self.agents}
        self.trackers = {leaf: self._tracker(leaf) for leaf in leaves(self.system.graph)}
        self.inner_steps = 0
        self.node_steps = dict.fromkeys(self.system.graph.nodes, 0)  # cumulative, per node's subtree
        policies = {a: self._deterministic(a) for a in self.agents}
        for agent, model in self.models.items():
            model.set_env(self._training_env(agent, policies))
            if model.env is None:  # set_env always sets one; SB3 types the attribute Optional
                raise RuntimeError(f"SB3 model of {agent!r} has no env after set_env")
            model.env.seed(cfg.seed)
        self._restored_logs: dict[str, str] = {}
        self.meta_logger: Logger | None = None
        self._bar: Any = None
        self._start = time.time()
        self._elapsed_before = 0.0

    def _tracker(self, leaf: str) -> BestTracker:
        learner = self.system.learners[leaf]
        env = self.system.graph.nodes[leaf]["config"].env
        rng = np.random.default_rng(derived_seed(self.cfg.seed, "fresh", leaf))
        return BestTracker(leaf, env, learner.spec, self.cfg.evaluation.recheck_episodes, rng)

    def _deterministic(self, agent: str) -> Any:
        return lambda obs: self.models[agent].predict(obs, deterministic=True)[0]

    def _training_env(self, agent: str, policies: dict[str, Any]) -> VecEnv:
        """The factory as ``agent`` sees it, or (``train.n_envs`` > 1) the copies of its outer env."""
        venv = self.models[agent].get_env()
        if isinstance(venv, OuterVecEnv):  # build_system made it for train.n_envs > 1
            venv.on_step = self._on_vec_step
            return venv
        env = AgentEnv(self.factory, agent, policies, on_step=self._on_factory_step)
        return DummyVecEnv([lambda: env])

    # -- one factory step -------------------------------------------------------------
    def _on_factory_step(self, factory: FactoryEnv) -> None:
        nodes = self.system.outer_envs
        self._record(
            1,
            factory.last_inner_steps,
            {n: [factory.last_infos[n]] for n in nodes},
            {n: [factory.last_rewards[n]] for n in nodes},
        )

    def _on_vec_step(self, venv: OuterVecEnv) -> None:
        """Each copy's step is a meta-step: the trackers see every copy's agent, logs the mean."""
        self.factory.num_steps += venv.num_envs
        node, infos = venv.envs[0].node, venv.last_infos
        self._record(
            venv.num_envs,
            sum(int(i["inner_steps"]) for i in infos),
            {node: infos},
            {node: [float(r) for r in venv.last_rewards]},
        )

    def _record(
        self,
        steps: int,
        inner_steps: int,
        infos: dict[str, list[dict[str, Any]]],
        rewards: dict[str, list[float]],
    ) -> None:
        """Offer the generated leaves to the trackers and log one row (means over SB3's env copies)."""
        backend, log, num_steps = self.system.backend, self.meta_logger, self.factory.num_steps
        assert log is not None
        self.inner_steps += inner_steps
        log.record("meta_step", num_steps)
        log.record("inner_steps", self.inner_steps)
        for node, node_infos in infos.items():
            self.node_steps[node] += sum(int(info["inner_steps"]) for info in node_infos)
            log.record(f"{node}/reward", float(np.mean(rewards[node])))
            log.record(f"{node}/inner_steps", self.node_steps[node])
            for leaf in node_infos[0]["generated"]:
                tracker = self.trackers[leaf]
                for info in node_infos:
                    tracker.offer(backend, info["generated"][leaf], info["scores"][leaf])
                    self.node_steps[leaf] += int(info["child_steps"][leaf])
                log.record(f"{leaf}/score", float(np.mean([info["scores"][leaf] for info in node_infos])))
                log.record(f"{leaf}/best", tracker.best_score)
                log.record(f"{leaf}/inner_steps", self.node_steps[leaf])
        log.dump(num_steps)
        for agent, model in self.models.items():
            model.logger.record("rein2/meta_step", num_steps)
            model.logger.record("rein2/reward", float(np.mean(rewards[agent])))
            model.logger.record("rein2/inner_steps", self.inner_steps)
            for leaf, tracker in self.trackers.items():
                model.logger.record(f"rein2/{leaf}_best", tracker.best_score)
        if self._bar is not None:
            self._bar.update(steps)

    # -- the loop ---------------------------------------------------------------------
    def _block(self, agent: str, size: int) -> int:
        model = self.models[agent]
        if isinstance(model, OnPolicyAlgorithm):  # learn() always finishes a whole rollout
            rollout = model.n_steps * model.n_envs
            size = math.ceil(size / rollout) * rollout
        return size

    def _join_factory(self, agent: str) -> None:
        """Start the agent's block from the factory's current state, not from where its last block stopped.

        SB3 resumes ``learn`` from ``model._last_obs`` and resets its env when that is None.
        In the factory the other agents moved on in between: a stale observation would pair
        with the wrong transition, and a reset would cut the running outer episode short and
        replay the evaluation seeds of ``reset(seed)``. Only the first block ever resets.
        """
        if not self.factory.agents:  # no episode running yet: SB3's reset starts one
            return
        model = self.models[agent]
        model._last_obs = self.factory.observe(agent)[None].copy()
        model._last_episode_starts = np.array([self.factory.episode_steps == 0])

    def run(self, meta_steps: int) -> RunResult:
        train = self.cfg.train
        every = train.checkpoint_every
        self._open_loggers()
        if self.factory.num_steps >= meta_steps:
            return self.finish()
        self._bar = _progress_bar(meta_steps, self.factory.num_steps) if train.progress_bar else None
        turn = 0
        next_ckpt = (self.factory.num_steps // every + 1) * every
        try:
            while self.factory.num_steps < meta_steps:
                agent = self.agents[turn % len(self.agents)]
                turn += 1
                block = train.block_steps if len(self.agents) > 1 else every
                size = min(block, next_ckpt - self.factory.num_steps, meta_steps - self.factory.num_steps)
                model = self.models[agent]
                self._join_factory(agent)
                with divergence_as_error(agent, model):
                    model.learn(self._block(agent, size), reset_num_timesteps=False, log_interval=1)
                if self.factory.num_steps >= next_ckpt or self.factory.num_steps >= meta_steps:
                    self.checkpoint()
                    next_ckpt = (self.factory.num_steps // every + 1) * every
        finally:
            if self._bar is not None:
                self._bar.close()
        return self.finish()

    # -- checkpoint -------------------------------------------------------------------
    def _state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        arrays: dict[str, np.ndarray] = {}
        envs_state = {}
        for node, env in self.system.outer_envs.items():
            envs_state[node] = {"rng": env.np_random.bit_generator.state, "t": env._t}
            arrays[f"prev/{node}"] = env._prev
            arrays[f"last_action/{node}"] = env._last_action
            for child in env.children:
                if isinstance(child, LeafChild) or child.learner is None:
                    arrays[f"weights/{node}/{child.node}"] = child.weights
        for (p, c), idx in self.system.subsets.items():
            arrays[f"subset/{p}/{c}"] = idx
        trackers = {}
        for leaf, tracker in self.trackers.items():
            trackers[leaf] = tracker.state()
            if tracker.best_weights is not None:
                arrays[f"best/{leaf}"] = tracker.best_weights
        state = {
            "fingerprint": config_fingerprint(self.cfg),
            "meta_steps": self.factory.num_steps,
            "inner_steps": self.inner_steps,
            "node_steps": self.node_steps,
            "elapsed": self._elapsed_before + time.time() - self._start,
            "agents": {
                a: {"num_timesteps": m.num_timesteps, "n_updates": getattr(m, "_n_updates", 0)}
                for a, m in self.models.items()
            },
            "envs": envs_state,
            "trackers": trackers,
            "last_rewards": self.factory.last_rewards,
            "last_steps": self.factory.last_steps,
        }
        return state, arrays

    def _log_files(self) -> dict[str, Path]:
        logs = {"meta_steps.csv": self.run_dir / "meta_steps" / "progress.csv"}
        for agent in self.agents:
            logs[f"sb3_{agent}.csv"] = self.run_dir / "sb3" / agent / "progress.csv"
        return logs

    def checkpoint(self) -> None:
        state, arrays = self._state()
        saves = {a: m.save for a, m in self.models.items()}
        save_checkpoint(self.run_dir / "checkpoint", state, arrays, saves, self._log_files())

    def restore(self) -> None:
        """Continue from ``run_dir/checkpoint``; raises CheckpointError and changes nothing on mismatch."""
        folder, state, arrays = load_checkpoint(self.run_dir / "checkpoint")
        if state.get("fingerprint") != config_fingerprint(self.cfg):
            raise CheckpointError(f"checkpoint in {folder} was made with a different config")
        for (p, c), idx in self.system.subsets.items():
            saved = arrays.get(f"subset/{p}/{c}")
            if saved is None or not np.array_equal(saved, idx):
                raise CheckpointError(f"checkpoint in {folder} has other weight subsets for {p} -> {c}")
        for agent, model in self.models.items():
            try:
                model.set_parameters(str(folder / "models" / f"{agent}.zip"), exact_match=True)
            except Exception as err:  # SB3 raises many kinds on a foreign zip
                raise CheckpointError(f"checkpoint model for {agent!r} cannot be loaded: {err}") from None
            model.num_timesteps = state["agents"][agent]["num_timesteps"]
            if hasattr(model, "_n_updates"):
                model._n_updates = state["agents"][agent]["n_updates"]
        for node, env in self.system.outer_envs.items():
            env.np_random.bit_generator.state = state["envs"][node]["rng"]
            env._t = state["envs"][node]["t"]
            env._prev = arrays[f"prev/{node}"]
            env._last_action = arrays[f"last_action/{node}"]
            for child in env.children:
                key = f"weights/{node}/{child.node}"
                if key in arrays:
                    child.weights[:] = arrays[key]
        for leaf, tracker in self.trackers.items():
            tracker.load_state(state["trackers"][leaf], arrays.get(f"best/{leaf}"))
        self.factory.num_steps = state["meta_steps"]
        self.factory.last_rewards = state["last_rewards"]
        self.factory.last_steps = state["last_steps"]
        self.inner_steps = state["inner_steps"]
        self.node_steps = state["node_steps"]
        self._elapsed_before = state["elapsed"]
        self._restored_logs = {
            name: (folder / "logs" / name).read_text()
            for name in self._log_files()
            if (folder / "logs" / name).exists()
        }

    def _open_loggers(self) -> None:
        """Open SB3 loggers (which truncate their CSV files) with the restored rows written back first."""
        formats: list[str] = list(self.cfg.train.log_formats)
        files = self._log_files()
        self.meta_logger = _logger(
            self.run_dir / "meta_steps",
            [f for f in formats if f != "stdout"] or ["csv"],
            self._restored_logs.get("meta_steps.csv"),
            self.factory.num_steps,
        )
        for agent, model in self.models.items():
            restored = self._restored_logs.get(f"sb3_{agent}.csv")
            folder = files[f"sb3_{agent}.csv"].parent
            model.set_logger(_logger(folder, formats, restored, model.num_timesteps))

    # -- the prepared agents ----------------------------------------------------------
    def finish(self) -> RunResult:
        """Export every leaf's best agent and the meta-learners; write ``result.json``."""
        out = self.run_dir
        results = export_prepared(self.system, self.trackers, out, self.cfg.evaluation.final_episodes)
        for agent, model in self.models.items():
            model.save(out / "models" / f"{agent}.zip")
        elapsed = self._elapsed_before + time.time() - self._start
        result = RunResult(out, self.factory.num_steps, self.inner_steps, elapsed, results)
        result.write()
        if self.meta_logger is not None:
            self.meta_logger.close()
        return result

    def close(self) -> None:
        self.system.close()


def _logger(folder: Path, formats: list[str], restored_csv: str | None, step: int) -> Logger:
    """An SB3 logger that continues a resumed run: CSV rows restored, later TensorBoard events purged."""
    logger = configure(str(folder), formats)
    for fmt in logger.output_formats:
        if isinstance(fmt, CSVOutputFormat) and restored_csv:
            fmt.file.write(restored_csv)
            fmt.file.flush()
            fmt.keys = restored_csv.splitlines()[0].split(",")
        elif isinstance(fmt, TensorBoardOutputFormat) and step > 0:
            # Events logged after the checkpoint by the killed run would show twice otherwise.
            fmt.writer.close()
            fmt.writer = SummaryWriter(log_dir=str(folder), purge_step=step + 1)
    return logger


def _progress_bar(total: int, done: int) -> Any:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from tqdm.rich import tqdm

        return tqdm(total=total, initial=done, desc="meta-steps", unit="step")
