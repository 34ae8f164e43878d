"""A study's trials: config x variant x seed, each with its final RunConfig, hash, lock and status.

Trials are config x variant x seed, with the id ``<label>-<variant>-s<seed>``; each trains in
``<results>/<study>/runs/<trial>/``. A finished trial is ``<trial>.json``, or its row of
``trials.csv`` (:mod:`rein2_tiers.study.record`), with the same config hash, snapshots and window
(the hash covers the config values that differ from the schema's defaults).
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import os
import subprocess
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rein2_tiers.config import RunConfig, load_config, parse_config
from rein2_tiers.errors import ConfigError, Rein2Error, RunDirError
from rein2_tiers.paper_values import PAPER_TABLE1
from rein2_tiers.rundir import RunLock
from rein2_tiers.study.overrides import apply_override, with_seed
from rein2_tiers.study.record import load_summary
from rein2_tiers.study.schema import StudyFile


def project_root(study_path: str | Path) -> Path:
    """The checkout a study file lives in (the nearest folder above it with pyproject.toml or .git).

    Configs are found relative to it; outside a checkout, the cwd.
    """
    start = Path(study_path).resolve().parent
    for folder in (start, *start.parents):
        if (folder / "pyproject.toml").is_file() or (folder / ".git").exists():
            return folder
    return Path.cwd()


DEFAULT_RESULTS = "rein2_results"


def default_results(study_path: str | Path) -> Path:
    """``./rein2_results``: the parent of a study's folder unless told otherwise (never the checkout,
    so a run writes nothing into the source tree; a study file's ``record`` names its committed one)."""
    return Path.cwd() / DEFAULT_RESULTS


@dataclass(frozen=True)
class Trial:
    """One config x variant x seed of a study, with its final RunConfig."""

    id: str
    group: int
    label: str
    config_path: str
    variant: str
    overrides: dict[str, Any]
    seed: int
    config: RunConfig
    snapshots: tuple[int, ...]
    window: int
    paper: str | None
    leaves: dict[str, str] = field(default_factory=dict)  # leaf id -> env id
    roots: tuple[str, ...] = ()
    window_kind: str = "centred"

    @property
    def config_hash(self) -> str:
        return config_hash(self.config)


def config_hash(cfg: RunConfig) -> str:
    """sha256 of the trial's config values that differ from the schema's defaults (meta_steps too).

    Defaults are left out so that a new config key (with a default) added to rein2_tiers does not
    invalidate finished trials; the flip side: a changed default does not either.
    """
    data = cfg.model_dump(
        mode="json", exclude_defaults=True, exclude={"train": {"out_dir", "progress_bar", "log_formats"}}
    )
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def git_commit(root: Path) -> str | None:
    """The checkout's commit (``+dirty`` with uncommitted changes), recorded with each trial."""

    def git(*args: str) -> str:
        run = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10)
        return run.stdout.strip()

    try:
        head, dirty = git("rev-parse", "--short", "HEAD"), git("status", "--porcelain", "-uno")
    except (OSError, subprocess.SubprocessError):
        return None
    return (head + ("+dirty" if dirty else "")) or None


def _resolve_config(path: str, study_path: Path) -> Path:
    p = Path(path)
    for cand in (p, study_path.parent / p, project_root(study_path) / p):
        if cand.is_file():
            return cand
    return p  # load_config names the missing file


def _paper_cell(cfg: RunConfig, leaves: dict[str, str], roots: tuple[str, ...]) -> str | None:
    """``auto``: the Table 1 cell of a two-tier run's (env, root algorithm), if the paper has one."""
    if len(leaves) != 1 or len(roots) != 1:
        return None
    algo = next(n for n in cfg.hierarchy.nodes if n.id == roots[0]).learner.algo
    key = (next(iter(leaves.values())), algo.upper())
    return f"{key[0]}/{key[1]}" if key in PAPER_TABLE1 else None


def build_trials(study: StudyFile, study_path: str | Path) -> list[Trial]:
    """Expand the study into trials (config x variant x seed), each config validated."""
    study_path = Path(study_path)
    trials: list[Trial] = []
    seen: dict[str, str] = {}
    for g, group in enumerate(study.trials):
        where = f"{study_path}: trials[{g}]"
        try:
            base = load_config(_resolve_config(group.config, study_path))
        except ConfigError as err:
            raise ConfigError(f"{where}.config", str(err)) from None
        label = group.label or Path(group.config).stem.replace("-", "_")
        for variant, var_overrides in group.variants.items():
            merged = {**group.overrides, **var_overrides}
            for seed in group.seeds:
                trial_id = f"{label}-{variant}-s{seed}"
                if trial_id in seen:
                    raise ConfigError(
                        where, f"trial {trial_id} already comes from {seen[trial_id]}; set label"
                    )
                seen[trial_id] = f"trials[{g}]"
                data = base.model_dump(mode="json")
                data["seed"] = seed
                if group.meta_steps is not None:
                    data["train"]["meta_steps"] = group.meta_steps
                for key, value in merged.items():
                    src = "overrides" if key in group.overrides and key not in var_overrides else "variants"
                    loc = f"{where}.{src}{'' if src == 'overrides' else '.' + variant}.{key}"
                    try:
                        apply_override(data, key, with_seed(value, seed))
                    except ConfigError as err:
                        raise ConfigError(loc, err.message) from None
                data["name"] = trial_id
                data["train"].update(progress_bar=False, log_formats=["csv"])
                try:
                    cfg = parse_config(data)
                except ConfigError as err:
                    raise ConfigError(f"{where}.variants.{variant}", f"invalid config: {err}") from None
                snapshots = tuple(group.snapshots) or (cfg.train.meta_steps,)
                if snapshots[-1] > cfg.train.meta_steps:
                    raise ConfigError(
                        f"{where}.snapshots",
                        f"snapshot {snapshots[-1]} is after the last meta-step ({cfg.train.meta_steps})",
                    )
                leaves = {n.id: n.env.id for n in cfg.hierarchy.nodes if n.env is not None}
                children = {e.child for e in cfg.hierarchy.edges}
                roots = tuple(n.id for n in cfg.hierarchy.nodes if n.env is None and n.id not in children)
                paper = _paper_cell(cfg, leaves, roots) if group.paper == "auto" else group.paper
                trials.append(
                    Trial(
                        trial_id,
                        g,
                        label,
                        group.config,
                        variant,
                        merged,
                        seed,
                        cfg,
                        snapshots,
                        group.window,
                        paper,
                        leaves,
                        roots,
                        group.window_kind,
                    )
                )
    return trials


# -- one process per trial ---------------------------------------------------------------------
class TrialBusy(Rein2Error):
    """Another process holds the trial's lock: it is being trained elsewhere right now."""


def _lock_dir(run_dir: Path) -> Path:
    return run_dir.parent / ".locks" / run_dir.name  # beside, not in, the run directory (it may move)


@contextmanager
def trial_lock(run_dir: Path) -> Iterator[None]:
    """Exclusive ownership of a trial while a process trains it (``rundir.RunLock`` on its lock folder)."""
    folder = _lock_dir(run_dir)
    os.makedirs(folder, exist_ok=True)
    try:
        lock = RunLock(folder).acquire()
    except RunDirError as err:
        raise TrialBusy(f"trial {run_dir.name} is being trained by another process ({err})") from None
    try:
        yield
    finally:
        lock.release()


def is_locked(run_dir: Path) -> bool:
    """Whether a process trains the trial of ``run_dir`` right now."""
    if not _lock_dir(run_dir).is_dir():
        return False
    try:
        with trial_lock(run_dir):
            return False
    except TrialBusy:
        return True


# -- the study on disk -----------------------------------------------------------------------
def trial_status(trial: Trial, out: Path) -> str:
    """finished | running (locked by a process) | failed | partial (a run directory) | changed | new.

    changed: a result of another config (or snapshots) and no run directory: it reruns from scratch.
    A trial recorded only in ``trials.csv`` is finished as one with its JSON.
    """
    data = load_summary(out, trial.id)
    if data:
        if (
            data.get("config_hash") == trial.config_hash
            and data.get("snapshots") == list(trial.snapshots)
            and data.get("window") == trial.window
            and data.get("window_kind", "centred") == trial.window_kind
        ):
            return "finished"
    if is_locked(out / "runs" / trial.id):
        return "running"
    if (out / "runs" / f"{trial.id}.error").is_file():
        return "failed"
    if (out / "runs" / trial.id).is_dir():
        return "partial"
    return "changed" if data else "new"


def matches(trial_id: str, patterns: Sequence[str] | None) -> bool:
    """Whether ``--only`` selects the trial: a glob, or a substring when it has no glob character."""
    if not patterns:
        return True
    return any(fnmatch.fnmatchcase(trial_id, p if any(c in p for c in "*?[") else f"*{p}*") for p in patterns)
