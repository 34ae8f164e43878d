"""The Python API: train a hierarchy, evaluate a prepared agent."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rein2_tiers.config import RunConfig, parse_config
from rein2_tiers.config.load import load_json_file
from rein2_tiers.config.schema import TORCH_THREADS
from rein2_tiers.errors import (
    CheckpointError,
    ConfigError,
    EvaluationStopped,
    Rein2Error,
    TrainingInterrupted,
    one_line,
)
from rein2_tiers.evaluation import Backend
from rein2_tiers.resume import FREE_ON_RESUME
from rein2_tiers.rundir import (
    RESULT,
    RunLock,
    check_run_paths,
    clear_outputs,
    create_run_dir,
    file_event,
    finished_steps,
    has_checkpoint,
    never_checkpointed,
    remove_empty_run_dir,
    remove_unstarted_run_dir,
    write_json_atomic,
)
from rein2_tiers.training.export import RunResult
from rein2_tiers.training.guard import api_config, checkpoint_steps, resume_dir, stopped, write_error
from rein2_tiers.training.state import StopSignals
from rein2_tiers.training.threads import torch_threads as threads

if TYPE_CHECKING:
    from rein2_tiers.loop import Callbacks

CONFIG_COPY = "config.json"
"""The run's config, saved at the start, so a refused ``--resume`` can say which keys differ."""


def with_overrides(
    cfg: RunConfig,
    *,
    seed: int | None = None,
    meta_steps: int | None = None,
    backend: str | None = None,
    quiet: bool = False,
    verbose: bool = False,
) -> RunConfig:
    """A copy of ``cfg`` with the CLI's overrides applied, validated like the YAML.

    ``quiet``: no SB3 tables on stdout (``rein2 train`` without ``-v``); ``verbose``: SB3's tables
    on stdout even where the config's ``train.log_formats`` leaves them out (``-v``).
    """
    data = cfg.model_dump()
    if seed is not None:
        data["seed"] = seed
    if meta_steps is not None:
        data["train"]["meta_steps"] = meta_steps
    if backend is not None:
        data["evaluation"]["backend"] = backend
    if quiet:
        data["train"]["log_formats"] = [f for f in data["train"]["log_formats"] if f != "stdout"]
    if verbose and "stdout" not in data["train"]["log_formats"]:
        data["train"]["log_formats"].append("stdout")
    return parse_config(data)


def new_run_dir(cfg: RunConfig, out_dir: str | Path | None = None, label: str | None = None) -> Path:
    """``out_dir/name``, or ``name_1``, ``name_2``... so a run is never overwritten (atomic ``mkdir``)."""
    base = Path(out_dir if out_dir is not None else cfg.train.out_dir)
    return create_run_dir(base, cfg.name, label or ("out_dir" if out_dir is not None else "train.out_dir"))


def check_config(cfg: RunConfig) -> RunConfig:
    """What ``rein2 validate`` checks: values (again: ``model_copy`` skips validation), the graph,
    every learner built (serial backend, nothing run), the backend's optional dependency.

    Returns the config, validated afresh.
    """
    from rein2_tiers.evaluation.serial import SerialBackend
    from rein2_tiers.wiring import build_system

    cfg = parse_config(cfg.model_dump())
    build_system(cfg, SerialBackend())  # every learner built; nothing evaluated, nothing to close
    check_backend(cfg)
    return cfg


def check_backend(cfg: RunConfig) -> None:
    """The ray backend needs Ray installed; say so before a run starts, not when it builds the backend."""
    import importlib.util

    if cfg.evaluation.backend == "ray" and importlib.util.find_spec("ray") is None:
        from rein2_tiers.evaluation.ray import INSTALL_HINT

        raise ConfigError("evaluation.backend", INSTALL_HINT)


def _config_dump(cfg: RunConfig) -> dict[str, Any] | None:
    try:
        return cfg.model_dump(mode="json")
    except Exception:  # Python objects in learner kwargs (API use): no saved copy, no diff
        return None


def _differences(old: Any, new: Any, path: str = "") -> list[str]:
    if isinstance(old, dict) and isinstance(new, dict):
        out: list[str] = []
        for key in sorted(set(old) | set(new), key=str):
            sub = f"{path}.{key}" if path else str(key)
            section, _, name = sub.partition(".")
            if name in FREE_ON_RESUME.get(section, ()):  # keys a resumed run may change
                continue
            out += _differences(old.get(key), new.get(key), sub)
        return out
    if isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        return [
            d
            for i, (a, b) in enumerate(zip(old, new, strict=True))
            for d in _differences(a, b, f"{path}[{i}]")
        ]
    return [] if old == new else [f"{path} ({old!r} -> {new!r})"]


def _check_same_config(cfg: RunConfig, run_dir: Path) -> None:
    saved_path = run_dir / CONFIG_COPY
    now = _config_dump(cfg)
    if now is None or not saved_path.is_file():
        return  # the checkpoint's fingerprint still guards it
    try:
        saved = load_json_file(saved_path, "saved config")
    except ConfigError:
        return
    try:  # an earlier version's copy lacks later keys: today's schema fills in their defaults
        saved = parse_config(saved).model_dump(mode="json")
    except Exception:
        pass  # no longer valid: compare as written
    diff = _differences(saved, now)
    if diff:
        shown = "; ".join(diff[:5]) + (f"; and {len(diff) - 5} more" if len(diff) > 5 else "")
        raise CheckpointError(
            f"checkpoint in {run_dir / 'checkpoint'} was made with a different config: {shown}"
        )


def _save_free_keys(cfg: RunConfig, run_dir: Path) -> None:
    """On resume, ``config.json`` takes the keys the run may change (a longer ``meta_steps``), so it
    stays the run; every other key is kept as written (its fingerprint still matches the checkpoint)."""
    from rein2_tiers.resume import _FREE

    path, now = run_dir / CONFIG_COPY, _config_dump(cfg)
    try:
        saved = load_json_file(path, "saved config")
    except ConfigError:
        return
    if now is None or not isinstance(saved, dict):
        return
    for section, keys in _FREE.items():
        if isinstance(saved.get(section), dict):
            saved[section].update({k: now[section][k] for k in keys if k in now.get(section, {})})
    write_json_atomic(path, saved)


def train(
    config: RunConfig | Mapping[str, Any] | str | Path,
    *,
    seed: int | None = None,
    meta_steps: int | None = None,
    verbose: bool = False,
    out_dir: str | Path | None = None,
    resume: str | Path | None = None,
    backend: Backend | None = None,
    out_label: str | None = None,
    callbacks: Callbacks | None = None,
    summary_every: float = 0.0,
) -> RunResult:
    """Train every learning node of the hierarchy and export the prepared agents.

    The config is checked in full (every model built) before any file is written. A new run
    gets its own directory; ``resume`` continues an unfinished one. Either way the run
    directory is locked for the duration (one writer per run directory).

    ``train(config, seed=1)`` is ``rein2 train CONFIG --seed 1``: the same run directory files, byte
    for byte, and as quiet (no SB3 tables; the progress bar as ``train.progress_bar`` says). The run
    trains on ``config.train.torch_threads`` torch threads (default 1), the caller's count restored after.

    Args:
        config: a RunConfig, a mapping (validated like the YAML) or the path of a YAML file.
        seed: overrides ``config.seed`` (``--seed``).
        meta_steps: overrides ``config.train.meta_steps`` (``--meta-steps``).
        verbose: also print SB3's tables on stdout at every rollout (``-v``); whatever
            ``train.log_formats`` says about ``stdout``, this decides it.
        out_dir: parent of the run directory (default: ``config.train.out_dir``).
        resume: an existing run directory to continue from its last checkpoint (one killed before
            its first checkpoint starts afresh in it). A finished run
            (``result.json`` exists) is returned as it is (a :class:`FinishedRunResult`) when it already has
            ``train.meta_steps``; with more, it is extended (unfinished until it ends again).
        backend: an evaluation backend instance (default: the one the config names). It stays
            open: whoever made it closes it (a backend built from the config is closed here).
        out_label: how error messages name ``out_dir`` (the CLI passes ``--out``).
        callbacks: per node id, SB3 callbacks (``EvalCallback``, ``CheckpointCallback``, your
            own) passed to that node's every ``learn()`` call, after the recorder.
        summary_every: print a one-line summary every this many seconds (0: never).

    Returns:
        The run's figures, per-node results, the leaves' prepared agents and the trained models
        (the loop itself is ``rein2_tiers.loop.run_training``).

    Raises:
        Rein2Error: a ConfigError, CheckpointError or RunDirError, naming the culprit.

    Examples:
        >>> from rein2_tiers import train
        >>> result = train("configs/tiny_two_tier.yaml", out_dir="runs")  # doctest: +SKIP
        >>> print(result.summary())  # doctest: +SKIP
    """
    cfg = api_config(config)
    cfg = with_overrides(cfg, seed=seed, meta_steps=meta_steps, quiet=not verbose, verbose=verbose)
    run_dir = resume_dir(resume) if resume is not None else None
    with StopSignals() as stop, threads(cfg.train.torch_threads):
        cfg = check_config(cfg)
        where = run_dir or Path(out_dir if out_dir is not None else cfg.train.out_dir) / cfg.name
        check_run_paths(where, [node.id for node in cfg.hierarchy.nodes])  # before anything is made
        if run_dir is None:
            run_dir = new_run_dir(cfg, out_dir, out_label)
        try:
            return _train_in(run_dir, cfg, stop, resume is not None, backend, callbacks, summary_every)
        except EvaluationStopped as cut:
            raise stopped(cut, run_dir) from None


class FinishedRunResult(RunResult):
    """What ``train(resume=...)`` returns for a run that had already finished: nothing was trained."""


def _train_in(
    run_dir: Path,
    cfg: RunConfig,
    stop: StopSignals,
    resume: bool,
    backend: Backend | None,
    callbacks: Callbacks | None,
    summary_every: float,
) -> RunResult:
    """:func:`train` once the run directory exists: lock it, then start, continue or restart the run."""
    with RunLock(run_dir) as lock:
        done = finished_steps(run_dir) if resume else None
        if resume:
            try:
                _check_same_config(cfg, run_dir)
            except Rein2Error:
                lock.leave_as_found()
                raise
            if done is not None and cfg.train.meta_steps <= done:
                return FinishedRunResult.read(run_dir)  # finished: nothing to resume, nothing changed
        fresh = done is None and never_checkpointed(run_dir)  # also: killed before its first checkpoint
        if resume and fresh:
            clear_outputs(run_dir)  # what the killed start wrote; it starts afresh, in place
        started = restored = False

        def unfinish() -> None:  # extending a finished run: unfinished again until the new result
            nonlocal restored
            restored = True
            if done is not None:
                (run_dir / RESULT).unlink()
            _save_free_keys(cfg, run_dir)

        def save_config() -> None:  # once every learner is built: the run has started
            nonlocal started
            if stop.signum is not None:  # stopped while it was being built: nothing new to keep
                if fresh:
                    raise TrainingInterrupted(stop.signum, str(run_dir), None, restart=not resume)
                steps = checkpoint_steps(run_dir)
                raise TrainingInterrupted(stop.signum, str(run_dir), steps, when=" as it resumed", cut=True)
            started = True
            dump = _config_dump(cfg)
            if dump is not None and not (resume and (run_dir / CONFIG_COPY).is_file()):
                write_json_atomic(run_dir / CONFIG_COPY, dump)
            file_event("config_written")

        from rein2_tiers.loop import run_training

        try:
            return run_training(
                cfg,
                run_dir,
                resume=not fresh,
                backend=backend,
                callbacks=callbacks,
                summary_every=summary_every,
                on_built=save_config,
                on_restored=unfinish,
            )
        except OSError as err:
            problem = write_error(err, run_dir)
            if problem is None:
                raise
            if not resume and not has_checkpoint(run_dir):
                remove_unstarted_run_dir(run_dir)
            raise problem from None
        except Rein2Error:
            if not resume and not has_checkpoint(run_dir):  # refused in its first steps: no run left
                remove_unstarted_run_dir(run_dir)
            if resume and not restored:  # a refused resume touches nothing, a stale lock file included
                lock.leave_as_found()
            raise
        except BaseException:
            if not resume and not started:  # it could not even start: no run directory left
                remove_empty_run_dir(run_dir)
            raise


def evaluate_prepared(
    path: str | Path,
    env_id: str,
    episodes: int = 100,
    seed: int = 0,
    algo: str | None = None,
    *,
    trust: bool = False,
    torch_threads: int = TORCH_THREADS,
    env_kwargs: Mapping[str, Any] | None = None,
) -> tuple[float, float]:
    """Mean and std of a saved SB3 agent's return, with SB3's own ``evaluate_policy``.

    ``env_kwargs`` go to ``gymnasium.make`` (a family member's physics, e.g. ``{"force_sign": -1}``).

    The zip is loaded without unpickling anything (``rein2_tiers.prepared``) unless
    ``trust`` is true; ``algo`` (default: read from the zip) must match the zip's. The agent
    acts on ``torch_threads`` torch threads (as a run trains: ``train.torch_threads``).

    Raises:
        Rein2Error: a bad argument (ConfigError) or a zip that cannot be loaded (AgentFileError).
    """
    import gymnasium as gym
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor

    from rein2_tiers.prepared import load_agent
    from rein2_tiers.transfer.families import FAMILIES, bare_id, check_kwargs, family_of

    if episodes < 1:
        raise ConfigError("episodes", f"must be at least 1, got {episodes}")
    if seed < 0:
        raise ConfigError("seed", f"must be >= 0, got {seed}")
    if isinstance(torch_threads, bool) or not isinstance(torch_threads, int) or torch_threads < 1:
        raise ConfigError("torch_threads", f"must be an integer >= 1, got {torch_threads!r}")
    try:
        gym.spec(env_id)
    except gym.error.Error as err:
        raise ConfigError("env", f"unknown gymnasium env {env_id!r} ({err})") from None
    kwargs = dict(env_kwargs or {})
    if bare_id(env_id) in FAMILIES:
        check_kwargs(family_of(env_id), kwargs)
    try:  # Monitor: SB3's evaluate_policy wants it for true episode returns
        env = Monitor(gym.make(env_id, **kwargs))
    except (gym.error.Error, ImportError, TypeError, ValueError) as err:
        shown = f"{env_id!r} with kwargs {kwargs}" if kwargs else repr(env_id)
        raise ConfigError("env", one_line(f"gymnasium cannot make {shown}: {err}")) from None
    try:
        model = load_agent(path, env, env_id, algo, trust=trust)
        env.reset(seed=seed)
        with threads(torch_threads):
            rewards, _ = evaluate_policy(
                model, env, n_eval_episodes=episodes, deterministic=True, return_episode_rewards=True
            )
    finally:
        env.close()
    return float(np.mean(rewards)), float(np.std(rewards))
