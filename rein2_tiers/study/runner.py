"""Running trials: one trial in a worker (``run_trial``), many in local processes or on Ray.

Rerunning a study skips finished trials and resumes the others from their checkpoint; a run
directory whose checkpoint does not match (another config, corrupt) is moved to
``runs/<trial>.stale`` and the trial starts afresh. Raising ``meta_steps`` continues finished runs
from their last checkpoint (the hash changes, the checkpoint still matches); lowering it retrains
(a checkpoint cannot be rewound). Each trial trains with the progress bar off and CSV logs only, on
its config's ``train.torch_threads`` (default 1: a worker shares the machine with the other trials).
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import shutil
import signal
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from functools import partial
from pathlib import Path
from typing import Any

from rein2_tiers.config import parse_config
from rein2_tiers.paper_values import solve_threshold
from rein2_tiers.study.format import SIDECAR, read_progress, write_trial
from rein2_tiers.study.metrics import downsample, summarise_leaf
from rein2_tiers.study.record import record
from rein2_tiers.study.trials import Trial, git_commit, trial_lock

Job = dict[str, Any]
Done = Callable[[Job, Callable[[], dict[str, Any]]], None]


def _train_or_resume(cfg: Any, run_dir: Path, callbacks: Any = None) -> tuple[Any, int | None, str | None]:
    """Train ``cfg`` in ``run_dir``, resuming it when it holds a matching checkpoint."""
    from rein2_tiers.errors import CheckpointError
    from rein2_tiers.run import train

    result, resumed_from, restarted = None, None, None
    progress = run_dir / "meta_steps" / "progress.csv"
    target = cfg.train.meta_steps
    if run_dir.exists():
        before = read_progress(progress) if progress.is_file() else {}
        logged = int(before["meta_step"][-1]) if before else 0
        side = run_dir / SIDECAR
        longest = json.loads(side.read_text())["meta_steps"] if side.is_file() else logged
        try:
            if longest > target:  # a checkpoint cannot be rewound
                raise CheckpointError(f"the run went to {longest} meta-steps, the trial wants {target}")
            result = train(cfg, resume=run_dir, callbacks=callbacks)
            resumed_from = logged
        except CheckpointError as err:  # no checkpoint yet, corrupt, made with another config, too long
            restarted = str(err)
            stale = run_dir.with_name(run_dir.name + ".stale")
            shutil.rmtree(stale, ignore_errors=True)
            run_dir.rename(stale)
    if result is None:
        result = train(cfg, out_dir=run_dir.parent, callbacks=callbacks)
    if Path(result.run_dir).resolve() != run_dir.resolve():
        raise RuntimeError(f"trial {run_dir.name} trained in {result.run_dir}, not {run_dir}")
    (run_dir / SIDECAR).write_text(json.dumps({"meta_steps": target}) + "\n")
    return result, resumed_from, restarted


def run_trial(job: Job, callbacks: Any = None) -> dict[str, Any]:
    """Train (or resume) one trial in ``job['run_dir']``; return its summary and downsampled CSV.

    ``callbacks`` (per node id, as for ``train``) watch the training: ``rein2 study tune``'s pruner.
    """
    cfg = parse_config(job["config"])
    run_dir = Path(job["run_dir"])
    start = time.time()
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    with trial_lock(run_dir):
        result, resumed_from, restarted = _train_or_resume(cfg, run_dir, callbacks)
    cols = read_progress(run_dir / "meta_steps" / "progress.csv")
    kind = job.get("window_kind", "centred")
    leaves: dict[str, dict[str, Any]] = {}
    for leaf, env_id in job["leaves"].items():
        threshold = solve_threshold(env_id)
        kwargs = next(n.env.kwargs for n in cfg.hierarchy.nodes if n.id == leaf and n.env is not None)
        entry = {
            "env_id": env_id,
            "env_kwargs": dict(kwargs),
            **summarise_leaf(cols, leaf, job["snapshots"], job["window"], threshold, kind),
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
        **({} if kind == "centred" else {"window_kind": kind}),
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


def make_job(trial: Trial, out: Path, commit: str | None = None) -> Job:
    """What a worker needs to run a trial: plain JSON-able data (it may cross to another machine)."""
    return {
        "id": trial.id,
        "config": trial.config.model_dump(mode="json"),
        "config_hash": trial.config_hash,
        "run_dir": str((out / "runs" / trial.id).absolute()),
        "snapshots": list(trial.snapshots),
        "window": trial.window,
        "window_kind": trial.window_kind,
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


def prepare(out: Path) -> None:
    """The results folder; a new ``runs/`` gets a .gitignore (delete it to commit the run directories)."""
    runs = out / "runs"
    if not runs.is_dir():
        runs.mkdir(parents=True)
        (runs / ".gitignore").write_text("# the trials' run directories: not committed by default\n*\n")


def run_trials(
    trials: Sequence[Trial],
    out: Path,
    workers: int = 2,
    ray: bool = False,
    address: str | None = None,
    log: Callable[[str], None] = print,
    root: Path | None = None,
) -> dict[str, str]:
    """Run the trials (``workers`` at once); write each one's files as it finishes. id -> ok | error."""
    prepare(out)
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # inherited by the workers, read before their numpy loads
    commit = git_commit(root or Path.cwd()) if trials else None
    jobs = [make_job(t, out, commit) for t in trials]
    outcome: dict[str, str] = {}

    def done(job: Job, get: Callable[[], dict[str, Any]]) -> None:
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
        if job.get("requeued"):
            result["summary"]["requeued"] = job["requeued"]
        write_trial(out, result["summary"], result["csv"])
        record(out)  # its row in trials.csv: the study's record, kept when the trial files are not
        (out / "runs" / f"{job['id']}.error").unlink(missing_ok=True)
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
            done(job, partial(run_trial, job))
    elif ray or address:
        from rein2_tiers.study.cluster import run_on_ray

        run_on_ray(run_trial, jobs, workers, address, done, log)
    else:
        _run_processes(jobs, workers, done)
    return outcome


def _run_processes(jobs: list[Job], workers: int, done: Done) -> None:
    with ProcessPoolExecutor(
        max_workers=min(workers, len(jobs)),
        mp_context=mp.get_context("spawn"),
        initializer=_stop_with_parent,
        initargs=(os.getpid(),),
    ) as pool:
        pending: dict[Future[dict[str, Any]], Job] = {
            pool.submit(in_worker, run_trial, job): job for job in jobs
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


_STOPPED_BY: int | None = None  # in a pool worker: the signal that stopped one of its trials
_TRAINING = False  # in a pool worker: a trial is in training


def in_worker(fn: Callable[[Job], dict[str, Any]], job: Job) -> dict[str, Any]:
    """Run ``fn(job)`` in a pool worker, unless a stop signal has reached this worker.

    A worker that a stop (SIGINT / SIGTERM) reached refuses the jobs queued for it, so the study
    stops with the trial it was training, not after the next one (the pool hands a worker its next
    job before the study can cancel it). The refused trials have not started: the next run does them.
    """
    global _STOPPED_BY, _TRAINING
    from rein2_tiers.errors import TrainingInterrupted

    if _STOPPED_BY is not None:
        raise TrainingInterrupted(_STOPPED_BY, job["run_dir"], None, restart=True)
    _TRAINING = True
    try:
        return fn(job)
    except TrainingInterrupted as stop:
        _STOPPED_BY = stop.signum
        raise
    finally:
        _TRAINING = False


def _stop_with_parent(parent: int) -> None:
    """Pool initializer: a worker whose study process died stops too, instead of training on as an
    orphan (and racing the next study for the same run directory). SIGTERM first, so a trial in
    training stops at its next safe point (an SB3 update is cut after the grace); the worker exits
    as soon as the trial has let go of its files and lock, and after 20 s in any case."""

    from rein2_tiers.evaluation import stop

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        if stop.requested_at is None and _STOPPED_BY is None:  # a second signal would stop at once
            os.kill(os.getpid(), signal.SIGTERM)
        deadline = time.monotonic() + 20.0  # time to save a checkpoint
        while _TRAINING and time.monotonic() < deadline:
            time.sleep(0.1)
        os._exit(1)

    threading.Thread(target=watch, name="stop-with-parent", daemon=True).start()
