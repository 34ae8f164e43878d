"""Checkpoint and restore of a whole run, for a bit-identical ``--resume``.

A checkpoint is taken only where SB3 has no half-filled rollout: at the start of a rollout (one
agent: a callback inside its single ``learn()``) or at the end of a block (the factory's round
robin). It holds every model (policy + optimizer, ``SB3Learner.training_state``: counters, last
observation, episode starts, Monitor episodes), every outer env and its ``n_envs`` copies, the
factory, the best-agent trackers, the meta-step log, the schedule's turn and the global torch /
numpy / Python RNGs. Restoring all of it makes the next ``learn(reset_num_timesteps=False)``
continue exactly where the checkpointed run was (SB3 resets the env only when ``_last_obs`` is
None), so the resumed run's logs and result equal the uninterrupted run's, row for row.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError
from stable_baselines3.common.base_class import BaseAlgorithm

from rein2_tiers.config import RunConfig
from rein2_tiers.config.load import load_json_file
from rein2_tiers.envs.context_vec import ContextVecEnv
from rein2_tiers.envs.outer_vec import OuterVecEnv
from rein2_tiers.errors import CheckpointError, one_line
from rein2_tiers.run_context import RunContext
from rein2_tiers.training.checkpoint import (
    check_meta_log,
    join_arrays,
    load_checkpoint,
    save_checkpoint,
    split_arrays,
)
from rein2_tiers.training.recorder import flush_tensorboard
from rein2_tiers.training.state import (
    TrainerState,
    global_rng_state,
    pending_log_state,
    replay_buffer_state,
    restore_replay_buffer,
    set_global_rng_state,
)

_FREE = {
    "train": {"meta_steps", "out_dir", "log_formats", "progress_bar", "memory_limit_gb"},
    "evaluation": {"batch_rollouts"},
}
"""Keys a resumed run may change: the run length, logging, the memory limit and
``evaluation.batch_rollouts`` (none changes a result)."""
FREE_ON_RESUME = _FREE


def config_fingerprint(cfg: RunConfig) -> str:
    """What a checkpoint must match to be resumed: everything but the keys in ``_FREE``.

    Python objects in learner kwargs (API use: a schedule function, an activation class) count by
    their qualified name, which is the same in the process that resumes the run.
    """
    return _fingerprint(cfg.model_dump(mode="json", fallback=python_name))


def python_name(obj: Any) -> str:
    """``python:module.QualName`` of a Python object that JSON cannot hold."""
    name = getattr(obj, "__qualname__", None) or type(obj).__qualname__
    return f"python:{getattr(obj, '__module__', None) or type(obj).__module__}.{name}"


def _fingerprint(dump: dict[str, Any]) -> str:
    data = dict(dump)
    for section, keys in _FREE.items():
        if isinstance(data.get(section), dict):
            data[section] = {k: v for k, v in data[section].items() if k not in keys}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def flat(data: Any, prefix: str = "") -> dict[str, Any]:
    """Dotted key -> value; a list of mappings (nodes, edges) by index, other lists whole."""
    if isinstance(data, dict) and data:
        out: dict[str, Any] = {}
        for key, value in data.items():
            out.update(flat(value, f"{prefix}.{key}" if prefix else str(key)))
        return out
    if isinstance(data, list) and any(isinstance(v, dict) for v in data):
        return {k: v for i, item in enumerate(data) for k, v in flat(item, f"{prefix}[{i}]").items()}
    return {prefix: data}


def config_changes(saved: dict[str, Any], cfg: RunConfig) -> list[str]:
    """``key (old -> new)`` for every key outside ``_FREE`` where ``cfg`` differs from a saved dump."""
    old, new = flat(saved), flat(cfg.model_dump(mode="json", fallback=python_name))
    free = {f"{section}.{key}" for section, keys in _FREE.items() for key in keys}
    keys = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
    keys = [k for k in keys if not any(k == f or k.startswith(f + ".") for f in free)]
    return [f"{k} ({old.get(k)!r} -> {new.get(k)!r})" for k in keys]


def _different_config(folder: Path, tree: dict[str, Any], cfg: RunConfig) -> CheckpointError:
    """The refusal of a checkpoint made with another config, naming the keys when it saved its config."""
    saved = tree.get("config")
    changes = config_changes(saved, cfg) if isinstance(saved, dict) else []
    if not changes:
        return CheckpointError(
            f"checkpoint in {folder} was made with a different config (was config.json edited?)"
        )
    shown = "; ".join(changes[:5]) + (f"; and {len(changes) - 5} more" if len(changes) > 5 else "")
    return CheckpointError(f"checkpoint in {folder} was made with a different config: {shown}")


def made_by_an_earlier_schema(fingerprint: object, run_dir: Path, cfg: RunConfig) -> bool:
    """Whether a checkpoint whose fingerprint differs was made by this same config under an earlier
    rein2_tiers that lacked some of today's keys (each at its default now).

    The run's ``config.json`` is the config as that version dumped it: its fingerprint must be the
    checkpoint's, and read by today's schema (which fills the new keys' defaults) it must equal
    ``cfg`` outside ``_FREE``. So adding a config key with a default keeps every checkpoint valid.
    """
    from rein2_tiers.config import parse_config

    try:
        saved = load_json_file(run_dir / "config.json", "saved config")
        if _fingerprint(saved) != fingerprint:
            return False
        return config_fingerprint(parse_config(saved)) == config_fingerprint(cfg)
    except Exception:  # no copy, unreadable or no longer valid: not provably the same run
        return False


def log_files(run_dir: Path, agents: list[str]) -> dict[str, Path]:
    logs = {"meta_steps.csv": run_dir / "meta_steps" / "progress.csv"}
    for agent in agents:
        logs[f"sb3_{agent}.csv"] = run_dir / "sb3" / agent / "progress.csv"
    return logs


def _vec_copies(models: dict[str, BaseAlgorithm]) -> dict[str, OuterVecEnv]:
    """The agents that train on copies of their outer env (``n_envs``, or a conditioned top's tasks;
    copy 0 is in ``outer_envs``)."""
    out = {}
    for agent, model in models.items():
        env = model.get_env()
        env = env.venv if isinstance(env, ContextVecEnv) else env
        if isinstance(env, OuterVecEnv):
            out[agent] = env
    return out


def _contexts(models: dict[str, BaseAlgorithm]) -> dict[str, ContextVecEnv]:
    """The conditioned tops: agents that see their copies through each task's context."""
    return {a: env for a, m in models.items() if isinstance(env := m.get_env(), ContextVecEnv)}


def save_run_checkpoint(ctx: RunContext) -> None:
    """Write ``run_dir/checkpoint`` (atomically); call it only at a rollout start or a block end.

    ``ctx.turn`` is read now, when the checkpoint is taken: the round robin advances it before
    the block-end checkpoint, so a resumed run starts with the next block.
    """
    run_dir, system, factory, trackers, models = (
        ctx.run_dir,
        ctx.system,
        ctx.factory,
        ctx.trackers,
        ctx.models,
    )
    log = ctx.meta_log
    flush_tensorboard([log.logger, *(m.logger for m in models.values())])
    state = {
        "fingerprint": config_fingerprint(system.cfg),
        "config": system.cfg.model_dump(mode="json", fallback=python_name),  # names keys on a mismatch
        "meta_steps": log.meta_steps,
        "turn": ctx.turn,
        "log": log.state(),
        "agents": {a: system.learners[a].training_state() for a in models},
        "envs": {n: env.get_state() for n, env in system.outer_envs.items()},
        "vec_envs": {a: [e.get_state() for e in v.envs] for a, v in _vec_copies(models).items()},
        "contexts": {a: c.get_state() for a, c in _contexts(models).items()},
        "factory": _without_outer(factory.get_state()) if factory is not None else None,
        "subsets": {f"{p}/{c}": s.indices for (p, c), s in system.subsets.items()},
        "trackers": {leaf: t.state() for leaf, t in trackers.items()},
        "best": {leaf: t.best_weights for leaf, t in trackers.items() if t.best_weights is not None},
        "rng": global_rng_state(),
        "replay": {a: replay_buffer_state(m) for a, m in models.items()},
        "pending_logs": {a: pending_log_state(m.logger) for a, m in models.items()},
    }
    tree, arrays = split_arrays(state)
    saves = {a: m.save for a, m in models.items()}
    save_checkpoint(run_dir / "checkpoint", tree, arrays, saves, log_files(run_dir, list(models)))


def _without_outer(factory_state: dict[str, Any]) -> dict[str, Any]:
    """The factory's own state; its outer envs' are saved once, under ``envs``."""
    return {k: v for k, v in factory_state.items() if k != "outer"}


def restore_run(ctx: RunContext) -> dict[str, Any]:
    """:func:`_restore`; a state that does not fit this run is a CheckpointError, not a traceback."""
    try:
        return _restore(ctx)
    except CheckpointError:
        raise
    except (KeyError, IndexError, TypeError, ValueError, AttributeError) as err:
        what = (
            f"lacks {err}" if isinstance(err, KeyError) else f"has a bad value ({type(err).__name__}: {err})"
        )
        raise CheckpointError(
            one_line(f"checkpoint in {ctx.run_dir / 'checkpoint'} does not fit this run: its state {what}")
        ) from None


def _invalid(folder: Path, err: ValidationError) -> CheckpointError:
    first = err.errors()[0]
    where = ".".join(str(p) for p in first["loc"])
    return CheckpointError(
        one_line(f"checkpoint {folder} has an invalid state.json: {where}: {first['msg']}")
    )


def _restore(ctx: RunContext) -> dict[str, Any]:
    """Continue from ``run_dir/checkpoint``; raises CheckpointError and changes nothing on mismatch.

    Returns ``{"state", "logs"}``; the caller restores ``state["rng"]`` (the global RNGs) last,
    just before training resumes.
    """
    run_dir, system, factory, trackers, models = (
        ctx.run_dir,
        ctx.system,
        ctx.factory,
        ctx.trackers,
        ctx.models,
    )
    folder, tree, arrays = load_checkpoint(run_dir / "checkpoint")
    fingerprint = tree.get("fingerprint")
    if fingerprint != config_fingerprint(system.cfg) and not made_by_an_earlier_schema(
        fingerprint, run_dir, system.cfg
    ):
        raise _different_config(folder, tree, system.cfg)
    try:
        TrainerState.model_validate(tree)
    except ValidationError as err:
        raise _invalid(folder, err) from None
    state = join_arrays(tree, arrays)
    for (p, c), subset in system.subsets.items():
        saved = state.get("subsets", {}).get(f"{p}/{c}")
        if saved is None or not np.array_equal(saved, subset.indices):
            raise CheckpointError(f"checkpoint in {folder} has other weight subsets for {p} -> {c}")
    if sorted(state["agents"]) != sorted(models):
        raise CheckpointError(
            f"checkpoint in {folder} has agents {sorted(state['agents'])}, not {sorted(models)}"
        )
    for agent, learner_state in state["agents"].items():
        try:
            system.learners[agent].restore(str(folder / "models" / f"{agent}.zip"), learner_state)
        except Exception as err:  # SB3 raises many kinds on a foreign zip
            raise CheckpointError(f"checkpoint model for {agent!r} cannot be loaded: {err}") from None
    replay = state.get("replay", {})
    for agent, model in models.items():
        if agent in replay or getattr(model, "replay_buffer", None) is None:
            restore_replay_buffer(model, replay.get(agent))
        else:  # a checkpoint from before replay buffers were saved: not bit-identical, refused
            raise CheckpointError(f"checkpoint in {folder} holds no replay buffer for {agent!r}")
    if factory is not None:
        factory.set_state({**state["factory"], "outer": state["envs"]})
    else:
        for node, env in system.outer_envs.items():
            env.reset()  # gymnasium creates np_random lazily; set_state overwrites it
            env.set_state(state["envs"][node])
        for agent, venv in _vec_copies(models).items():
            saved_copies = state.get("vec_envs", {}).get(agent)
            if saved_copies is None or len(saved_copies) != len(venv.envs):
                raise CheckpointError(
                    f"checkpoint in {folder} does not hold the {len(venv.envs)} envs of {agent!r}"
                )
            for env, saved_env in zip(venv.envs, saved_copies, strict=True):
                env.reset()
                env.set_state(saved_env)
        for agent, context in _contexts(models).items():
            if agent not in state.get("contexts", {}):
                raise CheckpointError(f"checkpoint in {folder} holds no contexts of {agent!r}")
            context.set_state(state["contexts"][agent])
    for leaf, tracker in trackers.items():
        tracker.load_state(state["trackers"][leaf], state["best"].get(leaf))
    if state.get("rng") is not None:
        set_global_rng_state(state["rng"])  # here, so a bad one is a CheckpointError; again before learn()
    logs = {
        name: (folder / "logs" / name).read_text()
        for name in log_files(run_dir, list(state["agents"]))
        if (folder / "logs" / name).exists()
    }
    check_meta_log(folder, logs.get("meta_steps.csv"), state["meta_steps"], state["log"]["rewards"])
    return {"state": state, "logs": logs}
