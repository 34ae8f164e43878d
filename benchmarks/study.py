"""A resumable study: configs x variants x seeds, trained in parallel, summarised as the paper's Table 1.

    python benchmarks/study.py benchmarks/studies/cartpole_quick.yaml            # run (or continue) it
    python benchmarks/study.py STUDY.yaml --workers 2 --only '*zeros*'          # a subset of its trials
    python benchmarks/study.py STUDY.yaml --ray                                 # Ray tasks, local
    python benchmarks/study.py STUDY.yaml --address ray://head:10001            # Ray tasks, a cluster
    python benchmarks/study.py STUDY.yaml --list                                # trials and their status
    python benchmarks/study.py STUDY.yaml --report --plot                       # only report.md (+ PNGs)

A study file (every key is checked; an unknown key or a wrong type is one error naming it):

    name: cartpole_obs              # results go to benchmarks/results/cartpole_obs/
    description: observation ablation on CartPole   # optional, copied into the report
    trials:
      - config: configs/cartpole_ppo_dqn.yaml   # relative to the cwd, the study file or the repo root
        label: cartpole_ppo_dqn     # optional: the trial-id prefix (default: the config file's stem)
        seeds: [0, 1, 2]
        meta_steps: 2500            # optional: overrides train.meta_steps
        snapshots: [75, 1000, 2500] # meta-steps reported (default: [meta_steps])
        window: 50                  # a snapshot t averages the meta-steps in [t - w/2, t + w/2)
        paper: auto                 # Table 1 cells beside ours: auto (from env + root algo), ENV/ALGO or null
        overrides:                  # optional, applied to every variant first
          evaluation.backend: vector
        variants:                   # optional (default: one variant "base" with no overrides)
          paper: {}
          zeros: {nodes.meta.outer.observation: zeros}
          big_lr: {hierarchy.nodes.0.learner.kwargs.learning_rate: 1.0e-2, train.n_envs: 4}

An override is a dotted path into the config mapping (the YAML as written, with the defaults
filled in) applied before validation; ``{seed}`` in a string value becomes the trial's seed.
A list is indexed by position (``hierarchy.nodes.0``) or by
id: ``nodes.<id>`` / ``hierarchy.nodes.<id>`` selects the node with that id and ``edges.<child>``
the edge into that child (a forest: one parent per child). Missing mapping keys are created, so
``nodes.meta.learner.kwargs.policy_kwargs.net_arch: [256, 256]`` works.

Trials are config x variant x seed, with the id ``<label>-<variant>-s<seed>``; each trains in
``benchmarks/results/<study>/runs/<trial>/`` (progress bar off, CSV logs only, the config's
checkpointing). Rerunning the same command skips finished trials (``<trial>.json`` present with
the same config hash, snapshots and window; the hash covers the config values that differ from
the schema's defaults) and resumes the others from their checkpoint; a
run directory whose checkpoint does not match (another config, corrupt) is moved to
``runs/<trial>.stale`` and the trial starts afresh. Raising ``meta_steps`` continues the finished
runs from their last checkpoint (the hash changes, the checkpoint still matches); lowering it
retrains (a checkpoint cannot be rewound).

Per finished trial, ``benchmarks/results/<study>/<trial>.json`` (the snapshot values, the prepared
agent's final score, the first generated/best agent at the env's solve threshold) and
``<trial>.csv`` (the meta-step log downsampled to at most 500 rows: bin means of score and
reward, last best and step counts). ``report.md`` tabulates them per (config, variant) over
seeds. With ``train.n_envs > 1`` a log row is the mean of the n copies' agents, so "first
generated agent at the threshold" is the first row whose mean reached it.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # before numpy; inherited by spawned workers

import argparse
import copy
import csv
import fnmatch
import hashlib
import io
import json
import multiprocessing as mp
import re
import shutil
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from rein2_tiers.config import RunConfig, load_config, parse_config
from rein2_tiers.errors import ConfigError, Rein2Error
from rein2_tiers.paper_values import PAPER_TABLE1, SOLVE_THRESHOLD, paper_key, paper_keys

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
MAX_CSV_ROWS = 500
SIDECAR = "study_trial.json"  # in a run directory: the meta_steps the study last asked of it
_NAME = r"^[A-Za-z0-9_.+]+$"  # no '-' and no '/': trial ids stay unambiguous file names


# -- the study file -----------------------------------------------------------------------
class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class TrialGroup(_Strict):
    """One entry of ``trials``: a config, its variants and seeds, and what to report."""

    config: str = Field(min_length=1, description="config YAML path")
    label: str | None = Field(default=None, pattern=_NAME, description="trial-id prefix")
    seeds: list[int] = Field(min_length=1, description="one trial per seed and variant")
    variants: dict[str, dict[str, Any]] = Field(
        default_factory=lambda: {"base": {}}, description="name -> {dotted.path: value}"
    )
    overrides: dict[str, Any] = Field(default_factory=dict, description="applied to every variant first")
    meta_steps: int | None = Field(default=None, ge=1, description="overrides train.meta_steps")
    snapshots: list[int] = Field(default_factory=list, description="meta-steps to report")
    window: int = Field(default=50, ge=1, description="meta-steps averaged around a snapshot")
    paper: str | None = Field(default="auto", description="auto, ENV/ALGO or null")

    @field_validator("variants", mode="before")
    @classmethod
    def _empty_variant(cls, value: Any) -> Any:
        if isinstance(value, dict):  # ``zeros:`` with nothing after it is a variant without overrides
            return {k: ({} if v is None else v) for k, v in value.items()}
        return value

    @field_validator("variants")
    @classmethod
    def _variant_names(cls, value: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
        if not value:
            raise ValueError("needs at least one variant (or leave the key out)")
        for name in value:
            if not re.match(_NAME, name):
                raise ValueError(f"variant name {name!r} may use only letters, digits, '_', '.' and '+'")
        return value

    @field_validator("seeds")
    @classmethod
    def _seeds(cls, value: list[int]) -> list[int]:
        if any(s < 0 for s in value) or len(set(value)) != len(value):
            raise ValueError(f"seeds must be distinct and >= 0, got {value}")
        return value

    @field_validator("snapshots")
    @classmethod
    def _snapshots(cls, value: list[int]) -> list[int]:
        if any(s < 1 for s in value) or len(set(value)) != len(value):
            raise ValueError(f"snapshots must be distinct meta-steps >= 1, got {value}")
        return sorted(value)

    @field_validator("paper")
    @classmethod
    def _paper(cls, value: str | None) -> str | None:
        if value is not None and value != "auto" and paper_key(value) is None:
            raise ValueError(f"unknown paper cell {value!r}; use auto, null or one of {paper_keys()}")
        return value


class StudyFile(_Strict):
    """A whole study file."""

    name: str = Field(pattern=_NAME, description="results go to benchmarks/results/<name>/")
    description: str = Field(default="", description="shown at the top of the report")
    trials: list[TrialGroup] = Field(min_length=1, description="configs x variants x seeds")


def _loc(loc: Sequence[Any]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def load_study(path: str | Path) -> StudyFile:
    """Read and validate a study file; every error is one ConfigError naming the key."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as err:
        raise ConfigError("", f"cannot read study {str(path)!r}: {err.strerror}") from None
    except yaml.YAMLError as err:
        raise ConfigError(str(path), f"broken YAML: {err}") from None
    if not isinstance(data, dict):
        raise ConfigError(str(path), "a study file is a mapping with name and trials")
    try:
        return StudyFile.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        msg = "unknown key" if first["type"] == "extra_forbidden" else first["msg"]
        if first["type"].endswith("_type") and "input" in first:
            msg = f"{msg}, got {first['input']!r}"
        raise ConfigError(f"{path}: {_loc(first['loc'])}", msg) from None


# -- overrides ----------------------------------------------------------------------------
def _select(items: list[Any], key: str, where: str) -> int:
    """Index of ``key`` in a list: a position, a node ``id`` or an edge's ``child``."""
    if re.fullmatch(r"-?\d+", key):
        i = int(key)
        if not -len(items) <= i < len(items):
            raise ConfigError(where, f"index {i} out of range (the list has {len(items)} entries)")
        return i % len(items)
    for field_name in ("id", "child"):
        hits = [i for i, item in enumerate(items) if isinstance(item, dict) and item.get(field_name) == key]
        if len(hits) == 1:
            return hits[0]
    raise ConfigError(where, f"no entry with id (or child) {key!r}")


def apply_override(data: dict[str, Any], dotted: str, value: Any) -> None:
    """Set ``dotted`` (``a.b.0.c``, ``nodes.<id>.x``, ``edges.<child>.x``) in ``data`` in place."""
    parts = dotted.split(".")
    if parts[0] in ("nodes", "edges"):
        parts = ["hierarchy", *parts]
    if not all(parts):
        raise ConfigError(dotted, "empty component in the dotted path")
    node: Any = data
    for i, key in enumerate(parts):
        where = f"{dotted} (at {'.'.join(parts[: i + 1])})"
        last = i == len(parts) - 1
        if isinstance(node, list):
            j = _select(node, key, where)
            if last:
                node[j] = copy.deepcopy(value)
            else:
                node = node[j]
        elif isinstance(node, dict):
            if last:
                node[key] = copy.deepcopy(value)
            else:
                if node.get(key) is None:
                    node[key] = {}
                node = node[key]
        else:
            raise ConfigError(where, f"cannot go into a {type(node).__name__} ({node!r})")


# -- trials -------------------------------------------------------------------------------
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


def _git_commit() -> str | None:
    """The repository's commit (``+dirty`` with uncommitted changes), recorded with each trial."""
    import subprocess

    def git(*args: str) -> str:
        run = subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, timeout=10)
        return run.stdout.strip()

    try:
        head, dirty = git("rev-parse", "--short", "HEAD"), git("status", "--porcelain", "-uno")
    except (OSError, subprocess.SubprocessError):
        return None
    return (head + ("+dirty" if dirty else "")) or None


def _resolve_config(path: str, study_path: Path) -> Path:
    p = Path(path)
    for cand in (p, study_path.parent / p, ROOT / p):
        if cand.is_file():
            return cand
    return p  # load_config names the missing file


def _with_seed(value: Any, seed: int) -> Any:
    """``{seed}`` in a string override becomes the trial's seed (e.g. a per-seed ``init_from`` file)."""
    return value.replace("{seed}", str(seed)) if isinstance(value, str) else value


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
                        apply_override(data, key, _with_seed(value, seed))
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
                paper = group.paper
                if paper == "auto":
                    paper = None
                    if len(leaves) == 1 and len(roots) == 1:
                        algo = next(n for n in cfg.hierarchy.nodes if n.id == roots[0]).learner.algo
                        key = (next(iter(leaves.values())), algo.upper())
                        paper = f"{key[0]}/{key[1]}" if key in PAPER_TABLE1 else None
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
                    )
                )
    return trials


# -- metrics from a meta-step log ---------------------------------------------------------
def read_progress(path: Path) -> dict[str, np.ndarray]:
    """``meta_steps/progress.csv`` as float columns (blank cells are NaN), sorted by meta_step."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    cols = {
        k: np.array([float(r[k]) if r.get(k) not in (None, "") else np.nan for r in rows]) for k in rows[0]
    }
    order = np.argsort(cols["meta_step"], kind="stable")
    return {k: v[order] for k, v in cols.items()}


def _first_at(
    meta: np.ndarray, inner: np.ndarray, values: np.ndarray, threshold: float
) -> dict[str, int] | None:
    hits = np.flatnonzero(values >= threshold)
    if hits.size == 0:
        return None
    return {"meta_step": int(meta[hits[0]]), "inner_steps": int(inner[hits[0]])}


def _num(x: float) -> float | None:
    return None if x is None or not np.isfinite(x) else float(x)


def summarise_leaf(
    cols: dict[str, np.ndarray], leaf: str, snapshots: Iterable[int], window: int, threshold: float | None
) -> dict[str, Any]:
    """The snapshot values of one leaf and the first agents at the solve threshold."""
    meta, inner = cols["meta_step"], cols["inner_steps"]
    score, best = cols[f"{leaf}/score"], cols[f"{leaf}/best"]
    snaps = []
    for t in snapshots:
        lo, hi = t - window / 2, t + window / 2
        mask = (meta >= lo) & (meta < hi)
        at = np.flatnonzero(meta <= t)
        reached = at.size > 0 and meta[-1] >= t
        snaps.append(
            {
                "meta_step": int(t),
                "window": [lo, hi],
                "rows": int(mask.sum()),
                "score": _num(float(np.nanmean(score[mask]))) if mask.any() else None,
                "inner_steps": int(inner[at[-1]]) if reached else None,
                "best": _num(float(best[at[-1]])) if reached else None,
            }
        )
    first = None
    own = cols.get(f"{leaf}/inner_steps", inner)
    if threshold is not None:
        first = {
            "generated": _first_at(meta, own, score, threshold),
            "best": _first_at(meta, own, best, threshold),
        }
    quarter = max(1, len(meta) // 4)
    quarters = {
        "first": _num(float(np.nanmean(score[:quarter]))) if len(meta) else None,
        "last": _num(float(np.nanmean(score[-quarter:]))) if len(meta) else None,
    }
    return {
        "solve_threshold": threshold,
        "snapshots": snaps,
        "first_solved": first,  # inner_steps here: the leaf's own (its subtree's), not the run's
        "quarters": quarters,  # mean generated score over the first / last quarter of the run
        "leaf_inner_steps": int(own[-1]) if len(meta) else 0,
    }


def downsample(
    cols: dict[str, np.ndarray], leaves: Sequence[str], roots: Sequence[str], middles: Sequence[str] = ()
) -> str:
    """The meta-step log in at most MAX_CSV_ROWS bins: meta_step, inner_steps, score, best, reward.

    Bin means of score and reward; the last meta_step, inner_steps and best of each bin. With several
    leaves or roots the columns are ``<leaf>/score``, ``<leaf>/best``, ``<root>/reward``.
    """
    n = len(cols["meta_step"])
    bins = np.array_split(np.arange(n), min(n, MAX_CSV_ROWS)) if n else []
    spec: list[tuple[str, str, bool]] = [
        ("meta_step", "meta_step", False),
        ("inner_steps", "inner_steps", False),
    ]
    for leaf in leaves:
        pre = "" if len(leaves) == 1 else f"{leaf}/"
        spec += [(f"{pre}score", f"{leaf}/score", True), (f"{pre}best", f"{leaf}/best", False)]
        if len(leaves) > 1:  # a factory: each leaf's own inner steps (the x axis of a fair comparison)
            spec.append((f"{leaf}/inner_steps", f"{leaf}/inner_steps", False))
    for root in roots:
        spec.append(("reward" if len(roots) == 1 else f"{root}/reward", f"{root}/reward", True))
    for node in middles:
        spec.append((f"{node}/reward", f"{node}/reward", True))
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([name for name, _, _ in spec])
    for b in bins:
        row = []
        for name, src, mean in spec:
            col = cols.get(src, np.full(n, np.nan))[b]
            value = float(np.nanmean(col)) if mean and np.isfinite(col).any() else float(col[-1])
            row.append(
                str(int(value)) if name.endswith("inner_steps") or name == "meta_step" else f"{value:.6g}"
            )
        writer.writerow(row)
    return out.getvalue()


class TrialBusy(Rein2Error):
    """Another process holds the trial's lock: it is being trained elsewhere right now."""


@contextmanager
def _trial_lock(run_dir: Path) -> Iterator[None]:
    """An exclusive lock on ``runs/<trial>.lock`` while a process trains the trial (Linux/macOS flock)."""
    import fcntl

    with open(run_dir.with_name(run_dir.name + ".lock"), "a") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise TrialBusy(f"trial {run_dir.name} is being trained by another process") from None
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def _is_locked(run_dir: Path) -> bool:
    lock = run_dir.with_name(run_dir.name + ".lock")
    if not lock.is_file():
        return False
    try:
        with _trial_lock(run_dir):
            return False
    except TrialBusy:
        return True


# -- one trial (runs in a worker process or a Ray task) -----------------------------------
def run_trial(job: dict[str, Any]) -> dict[str, Any]:
    """Train (or resume) one trial in ``job['run_dir']``; return its summary and downsampled CSV."""
    import torch

    from rein2_tiers.errors import CheckpointError
    from rein2_tiers.run import train

    torch.set_num_threads(1)
    cfg = parse_config(job["config"])
    run_dir = Path(job["run_dir"])
    progress = run_dir / "meta_steps" / "progress.csv"
    start = time.time()
    result, resumed_from, restarted = None, None, None
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    with _trial_lock(run_dir):
        target = cfg.train.meta_steps
        if run_dir.exists():
            before = read_progress(progress) if progress.is_file() else {}
            logged = int(before["meta_step"][-1]) if before else 0
            side = run_dir / SIDECAR
            longest = json.loads(side.read_text())["meta_steps"] if side.is_file() else logged
            try:
                if longest > target:  # a checkpoint cannot be rewound
                    raise CheckpointError(f"the run went to {longest} meta-steps, the trial wants {target}")
                result = train(cfg, resume=run_dir)
                resumed_from = logged
            except CheckpointError as err:  # no checkpoint yet, corrupt, made with another config, too long
                restarted = str(err)
                stale = run_dir.with_name(run_dir.name + ".stale")
                shutil.rmtree(stale, ignore_errors=True)
                run_dir.rename(stale)
        if result is None:
            result = train(cfg, out_dir=run_dir.parent)
        if Path(result.run_dir).resolve() != run_dir.resolve():
            raise RuntimeError(f"trial {job['id']} trained in {result.run_dir}, not {run_dir}")
        (run_dir / SIDECAR).write_text(json.dumps({"meta_steps": target}) + "\n")
    cols = read_progress(progress)
    leaves: dict[str, dict[str, Any]] = {}
    for leaf, env_id in job["leaves"].items():
        threshold = SOLVE_THRESHOLD.get(env_id)
        kwargs = next(n.env.kwargs for n in cfg.hierarchy.nodes if n.id == leaf and n.env is not None)
        entry = {
            "env_id": env_id,
            "env_kwargs": dict(kwargs),
            **summarise_leaf(cols, leaf, job["snapshots"], job["window"], threshold),
        }
        prep = result.leaves[leaf]
        entry["prepared"] = {
            "mean": prep.mean,
            "std": prep.std,
            "episodes": prep.episodes,
            "solved": None if threshold is None else bool(prep.mean >= threshold),
        }
        leaves[leaf] = entry
    nodes = {
        n: {
            "reward_start": r.reward_start,
            "reward_end": r.reward_end,
            "best": r.best,
            "inner_steps": r.inner_steps,
        }
        for n, r in result.nodes.items()
        if n not in job["leaves"]
    }
    summary = {
        "trial": job["id"],
        **job["meta"],
        "config_hash": job["config_hash"],
        "snapshots": list(job["snapshots"]),
        "window": job["window"],
        "meta_steps": result.meta_steps,
        "inner_steps": result.inner_steps,
        "wall_seconds": round(result.wall_time, 2),
        "session_seconds": round(time.time() - start, 2),
        "resumed_from": resumed_from,
        "restarted": restarted,
        "leaves": leaves,
        "nodes": nodes,  # meta-learners: mean reward over the first / last 50 meta-steps, best, inner steps
        "finished_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    middles = [n for n in nodes if n not in job["roots"]]
    return {"summary": summary, "csv": downsample(cols, list(job["leaves"]), job["roots"], middles)}


def _job(trial: Trial, out: Path, commit: str | None = None) -> dict[str, Any]:
    return {
        "id": trial.id,
        "config": trial.config.model_dump(mode="json"),
        "config_hash": trial.config_hash,
        "run_dir": str(out / "runs" / trial.id),
        "snapshots": list(trial.snapshots),
        "window": trial.window,
        "leaves": trial.leaves,
        "roots": list(trial.roots),
        "meta": {
            "config": trial.config_path,
            "label": trial.label,
            "variant": trial.variant,
            "overrides": trial.overrides,
            "seed": trial.seed,
            "paper": trial.paper,
            "git": commit,
        },
    }


# -- the study on disk ----------------------------------------------------------------------
def trial_status(trial: Trial, out: Path) -> str:
    """finished | running (locked by a process) | failed | partial (a run directory) | changed | new.

    changed: a result of another config (or snapshots) and no run directory: it reruns from scratch.
    """
    path = out / f"{trial.id}.json"
    if path.is_file():
        try:
            data = json.loads(path.read_text())
        except ValueError:
            data = {}
        if (
            data.get("config_hash") == trial.config_hash
            and data.get("snapshots") == list(trial.snapshots)
            and data.get("window") == trial.window
        ):
            return "finished"
    if _is_locked(out / "runs" / trial.id):
        return "running"
    if (out / "runs" / f"{trial.id}.error").is_file():
        return "failed"
    if (out / "runs" / trial.id).is_dir():
        return "partial"
    return "changed" if path.is_file() else "new"


def _write_results(out: Path, result: dict[str, Any]) -> None:
    trial = result["summary"]["trial"]
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{trial}.csv").write_text(result["csv"])
    tmp = out / f"{trial}.json.tmp"
    tmp.write_text(json.dumps(result["summary"], indent=1) + "\n")
    tmp.replace(out / f"{trial}.json")  # the JSON last: its presence means the trial is finished
    (out / "runs" / f"{trial}.error").unlink(missing_ok=True)


def _prepare(out: Path) -> None:
    """The results folder; a new ``runs/`` gets a .gitignore (delete it to commit the run directories)."""
    runs = out / "runs"
    if not runs.is_dir():
        runs.mkdir(parents=True)
        (runs / ".gitignore").write_text("# the trials' run directories: not committed by default\n*\n")


def _matches(trial_id: str, patterns: Sequence[str] | None) -> bool:
    if not patterns:
        return True
    return any(fnmatch.fnmatchcase(trial_id, p if any(c in p for c in "*?[") else f"*{p}*") for p in patterns)


def run_trials(
    trials: Sequence[Trial],
    out: Path,
    workers: int = 2,
    ray: bool = False,
    address: str | None = None,
    log: Callable[[str], None] = print,
) -> dict[str, str]:
    """Run the trials (``workers`` at once); write each one's files as it finishes. id -> ok | error."""
    _prepare(out)
    commit = _git_commit() if trials else None
    jobs = [_job(t, out, commit) for t in trials]
    outcome: dict[str, str] = {}

    def done(job: dict[str, Any], get: Callable[[], dict[str, Any]]) -> None:
        try:
            result = get()
        except Exception as err:  # one trial's failure must not stop the others
            msg = f"{type(err).__name__}: {err}".splitlines()[0]
            if "TrialBusy" in type(err).__name__:  # Ray wraps it as RayTaskError(TrialBusy)
                outcome[job["id"]] = "busy"
                log(f"  skipped {job['id']}: {err}")
                return
            (out / "runs" / f"{job['id']}.error").write_text(msg + "\n")
            outcome[job["id"]] = msg
            log(f"  FAILED {job['id']}: {msg}")
            return
        _write_results(out, result)
        outcome[job["id"]] = "ok"
        s = result["summary"]
        how = f"resumed after meta-step {s['resumed_from']}" if s["resumed_from"] is not None else "new"
        scores = ", ".join(f"{v['prepared']['mean']:.1f}" for v in s["leaves"].values())
        log(
            f"  done {job['id']} ({how}): {s['meta_steps']} meta-steps, {s['inner_steps']:,} inner steps, "
            f"{s['session_seconds']:.0f} s; prepared {scores}"
        )

    if not jobs:
        return outcome
    if workers <= 0:  # in this process: for debugging
        for job in jobs:
            done(job, lambda job=job: run_trial(job))
    elif ray or address:
        _run_ray(jobs, workers, address, done)
    else:
        with ProcessPoolExecutor(
            max_workers=min(workers, len(jobs)),
            mp_context=mp.get_context("spawn"),
            initializer=_stop_with_parent,
            initargs=(os.getpid(),),
        ) as pool:
            pending: dict[Future[dict[str, Any]], dict[str, Any]] = {
                pool.submit(run_trial, job): job for job in jobs
            }
            try:
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        done(pending.pop(fut), fut.result)
            except KeyboardInterrupt:
                for fut in pending:
                    fut.cancel()
                raise
    return outcome


def _stop_with_parent(parent: int) -> None:
    """Pool initializer: a worker whose study process died stops too, instead of training on as an
    orphan (and racing the next study for the same run directory). SIGTERM first, so a trial in
    training saves its checkpoint; then, if it is still there, exit."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(20.0)  # time to save a checkpoint
        os._exit(1)

    threading.Thread(target=watch, name="stop-with-parent", daemon=True).start()


def _run_ray(
    jobs: list[dict[str, Any]],
    workers: int,
    address: str | None,
    done: Callable[[dict[str, Any], Callable[[], dict[str, Any]]], None],
) -> None:
    try:
        import ray
    except ImportError:
        raise ConfigError("--ray", "Ray is not installed: pip install 'rein2_tiers[ray]'") from None
    module = sys.modules[__name__]
    if module.__name__ != "__main__":  # workers need not find benchmarks/ on their path
        ray.cloudpickle.register_pickle_by_value(module)
    if address:
        ray.init(address=address)
    else:
        ray.init(num_cpus=workers, include_dashboard=False)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(run_trial)
        pending = {remote.remote(job): job for job in jobs}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                done(pending.pop(ref), lambda ref=ref: ray.get(ref))
    finally:
        ray.shutdown()


# -- the report ----------------------------------------------------------------------------
def _mean_std(values: Sequence[float | None], fmt: str = "{:.1f}") -> str:
    vals = [v for v in values if v is not None]
    if not vals:
        return "-"
    text = fmt.format(float(np.mean(vals)))
    if len(vals) > 1:
        text += " ± " + fmt.format(float(np.std(vals)))
    if len(vals) < len(values):
        text += f" (n={len(vals)})"
    return text


def _steps(values: Sequence[float | None]) -> str:
    vals = [v for v in values if v is not None]
    return f"{np.mean(vals):,.0f}" if vals else "-"


def _first(entries: Sequence[dict[str, int] | None]) -> str:
    cells = [f"{e['meta_step']} ({e['inner_steps']:,})" if e else "-" for e in entries]
    return ", ".join(cells)


def make_report(study: StudyFile, trials: Sequence[Trial], out: Path) -> str:
    """report.md: one row per (config, variant[, leaf]) with mean ± std over its finished seeds."""
    lines = [f"# Study {study.name}", ""]
    if study.description:
        lines += [study.description, ""]
    lines += [
        "Score @ t: mean score of the generated agents in the meta-step window [t - w/2, t + w/2), "
        "mean ± std over seeds (the paper's Table 1 cell beside it when t is one of its snapshots). "
        "Best @ t: best-so-far (re-checked) agent's score. Inner steps @ t: inner-env steps consumed by "
        "meta-step t (mean over seeds). Prepared: the best agent's final score on fresh episodes, per "
        "seed. Solved: seeds whose prepared agent reaches the env's threshold. First ≥ threshold: "
        "meta-step (inner steps) of the first generated agent, per seed.",
        "",
    ]
    finished: dict[str, dict[str, Any]] = {}
    status = {t.id: trial_status(t, out) for t in trials}
    for t in trials:
        if status[t.id] == "finished":
            finished[t.id] = json.loads((out / f"{t.id}.json").read_text())
    for g, group in enumerate(study.trials):
        members = [t for t in trials if t.group == g]
        if not members:
            continue
        first = members[0]
        snaps = first.snapshots
        key = paper_key(first.paper) if first.paper else None
        paper = PAPER_TABLE1.get(key) if key else None
        lines += [f"## {first.label} ({group.config}), window {first.window}", ""]
        head = ["variant", "seeds"]
        for t in snaps:
            head.append(f"score @ {t}")
            if paper and t in paper:
                head.append(f"paper @ {t}")
            head += [f"best @ {t}", f"inner steps @ {t}"]
        head += ["prepared (per seed)", "solved", "first ≥ threshold", "wall s"]
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for variant in group.variants:
            rows = [finished[t.id] for t in members if t.variant == variant and t.id in finished]
            if not rows:
                continue
            for leaf in first.leaves:
                label = variant if len(first.leaves) == 1 else f"{variant} / {leaf}"
                entries = [r["leaves"][leaf] for r in rows]
                cells = [label, ", ".join(str(r["seed"]) for r in rows)]
                for i, t in enumerate(snaps):
                    cells.append(_mean_std([e["snapshots"][i]["score"] for e in entries]))
                    if paper and t in paper:
                        cells.append(f"{paper[t]:g}")
                    cells.append(_mean_std([e["snapshots"][i]["best"] for e in entries]))
                    cells.append(_steps([e["snapshots"][i]["inner_steps"] for e in entries]))
                prepared = [e["prepared"] for e in entries]
                cells.append(", ".join(f"{p['mean']:.1f}" for p in prepared))
                solved = [p["solved"] for p in prepared]
                cells.append("-" if None in solved else f"{sum(solved)}/{len(solved)}")
                firsts = [e["first_solved"]["generated"] if e["first_solved"] else None for e in entries]
                cells.append(_first(firsts))
                cells.append(f"{np.mean([r['wall_seconds'] for r in rows]):.0f}")
                lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    unfinished = [t for t in trials if status[t.id] != "finished"]
    lines += [f"## Unfinished trials ({len(unfinished)} of {len(trials)})", ""]
    for t in unfinished:
        note = status[t.id]
        err = out / "runs" / f"{t.id}.error"
        if err.is_file():
            note += ": " + err.read_text().strip()
        progress = out / "runs" / t.id / "meta_steps" / "progress.csv"
        if status[t.id] == "partial" and progress.is_file():
            cols = read_progress(progress)
            done_steps = int(cols["meta_step"][-1]) if cols else 0
            note += f" ({done_steps} of {t.config.train.meta_steps} meta-steps logged)"
        lines.append(f"- {t.id}: {note}")
    if not unfinished:
        lines.append("none")
    return "\n".join(lines) + "\n"


def write_report(study: StudyFile, trials: Sequence[Trial], out: Path) -> str:
    text = make_report(study, trials, out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.md").write_text(text)
    return text


def write_plots(study: StudyFile, trials: Sequence[Trial], out: Path) -> list[Path]:
    """``<study>/<label>.png`` per trials entry: its finished trials' curves (``rein2 plot``)."""
    from rein2_tiers.plot import plot

    written = []
    for g in range(len(study.trials)):
        members = [t for t in trials if t.group == g and trial_status(t, out) == "finished"]
        if members:
            paper = [members[0].paper] if members[0].paper else []
            csvs = [out / f"{t.id}.csv" for t in members]
            written.append(plot(csvs, out / f"{members[0].label}.png", paper=paper, title=members[0].label))
    return written


# -- command line ----------------------------------------------------------------------------
def run_study(
    study_path: str | Path,
    *,
    workers: int = 2,
    ray: bool = False,
    address: str | None = None,
    only: Sequence[str] | None = None,
    results: str | Path = RESULTS,
    report_only: bool = False,
    plots: bool = False,
    log: Callable[[str], None] = print,
) -> tuple[Path, dict[str, str]]:
    """Run a study file (skipping finished trials) and write its report; (results folder, outcomes)."""
    study = load_study(study_path)
    trials = build_trials(study, study_path)
    out = Path(results) / study.name
    outcome: dict[str, str] = {}
    if not report_only:
        chosen = [t for t in trials if _matches(t.id, only)]
        if only and not chosen:
            raise ConfigError("--only", f"no trial matches {list(only)}")
        todo = []
        for t in chosen:
            st = trial_status(t, out)
            if st == "finished":
                outcome[t.id] = "skipped"
            else:
                todo.append(t)
        log(
            f"study {study.name}: {len(trials)} trials, {len(outcome)} finished (skipped), "
            f"{len(todo)} to run in {out}"
        )
        outcome.update(run_trials(todo, out, workers, ray, address, log))
    log(write_report(study, trials, out))
    if plots:
        for path in write_plots(study, trials, out):
            log(f"wrote {path}")
    return out, outcome


def rehash(trials: Sequence[Trial], out: Path) -> list[str]:
    """Re-stamp finished trials whose only difference is the config hash; the old one is kept.

    Only for changes of rein2_tiers that keep a config's behaviour (checked elsewhere: the main job
    gives the same numbers before and after); a trial that must train longer is left alone.
    """
    lines = []
    for trial in trials:
        path = out / f"{trial.id}.json"
        if not path.is_file():
            continue
        data = json.loads(path.read_text())
        same_plan = data.get("snapshots") == list(trial.snapshots) and data.get("window") == trial.window
        long_enough = int(data.get("meta_steps", 0)) >= trial.config.train.meta_steps
        if data.get("config_hash") == trial.config_hash or not (same_plan and long_enough):
            continue
        data["rehashed_from"] = data["config_hash"]
        data["config_hash"] = trial.config_hash
        path.write_text(json.dumps(data, indent=1) + "\n")
        lines.append(f"rehashed {trial.id}: {data['rehashed_from']} -> {trial.config_hash}")
    return lines


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments that say which study to run and where (shared with ``factory_study.py``)."""
    parser.add_argument("study", help="study YAML file")
    parser.add_argument("--workers", type=int, default=2, help="trials at once (0: in this process)")
    parser.add_argument("--ray", action="store_true", help="run trials as Ray tasks on a local Ray")
    parser.add_argument("--address", default=None, help="run trials as Ray tasks on this Ray cluster")
    parser.add_argument("--only", action="append", help="trial-id glob (or substring); repeatable")
    parser.add_argument("--results", default=str(RESULTS), help="parent of the study's results folder")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    add_run_arguments(parser)
    parser.add_argument("--report", action="store_true", help="only rewrite and print report.md")
    parser.add_argument("--list", action="store_true", help="list the trials and their status")
    parser.add_argument("--plot", action="store_true", help="also draw <study>/<label>.png per trials entry")
    parser.add_argument(
        "--rehash",
        action="store_true",
        help="after a rein2_tiers change that keeps behaviour (e.g. a default moved into the schema): "
        "accept finished trials of the same snapshots and length under the current config hash",
    )
    args = parser.parse_args(argv)
    try:
        if args.rehash:
            study = load_study(args.study)
            for line in rehash(build_trials(study, args.study), Path(args.results) / study.name):
                print(line)
            return 0
        if args.list:
            study = load_study(args.study)
            out = Path(args.results) / study.name
            for t in build_trials(study, args.study):
                print(f"{t.id}\t{trial_status(t, out)}\t{t.config_hash}")
            return 0
        _, outcome = run_study(
            args.study,
            workers=args.workers,
            ray=args.ray,
            address=args.address,
            only=args.only,
            results=args.results,
            report_only=args.report,
            plots=args.plot,
        )
    except Rein2Error as err:
        print(f"study: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: rerun the same command to resume", file=sys.stderr)
        return 130
    failed = [k for k, v in outcome.items() if v not in ("ok", "skipped")]
    if failed:
        print(f"{len(failed)} trial(s) not finished: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
