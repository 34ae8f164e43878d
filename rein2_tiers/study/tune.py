"""``rein2 study tune SEARCH.yaml``: an Optuna search over a study's dotted overrides, resumable.

The driver samples (TPE or random, seeded, through Optuna's ask/tell) and the workers train: local
processes (``workers``), Ray tasks on a local Ray (``ray``) or a cluster (``address``). Point n is
variant ``t<n>`` of the search's trials entry: its seed trials are ordinary study trials
(``<label>-t0003-s0.json`` / ``.csv``), its record is ``points/t0003.json`` (parameters, state,
objective, the values the pruner saw) and ``report.md`` lists every point, best first.

The Optuna study is the journal file ``optuna.journal`` in the search's folder. Rerunning the same
command continues the search up to ``n_trials``: a point left running by an interrupted run is
trained again with its parameters (its seeds resume from their checkpoints), and the sampler is
seeded with ``seed + n`` for point n, so an interrupted search samples what an uninterrupted one
would have (with one worker). The journal is not committed: when it is missing, it is rebuilt from
the point records (``points/*.json``, or ``points.jsonl`` which folds them: the committed one).
"""

from __future__ import annotations

import json
import math
import multiprocessing as mp
import os
import warnings
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from rein2_tiers.errors import ConfigError
from rein2_tiers.study.api import study_folder
from rein2_tiers.study.format import write_trial
from rein2_tiers.study.record import record as record_trials
from rein2_tiers.study.runner import _stop_with_parent, in_worker, make_job, prepare
from rein2_tiers.study.search import SearchFile, load_search, objective_value, point_trials
from rein2_tiers.study.trials import git_commit, project_root
from rein2_tiers.study.tune_report import read_points, write_points, write_tune_report
from rein2_tiers.study.tune_worker import run_point

JOURNAL = "optuna.journal"
Job = dict[str, Any]


def _optuna() -> Any:
    try:
        import optuna
    except ImportError:
        raise ConfigError(
            "rein2 study tune", "Optuna is not installed: pip install 'rein2_tiers[bench]'"
        ) from None
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


def _sampler(search: SearchFile, n: int) -> Any:
    """Point n's sampler: seeded with seed + n, so a resumed search samples as an uninterrupted one."""
    optuna = _optuna()
    s = search.search.sampler
    if s.name == "random":
        return optuna.samplers.RandomSampler(seed=s.seed + n)
    return optuna.samplers.TPESampler(seed=s.seed + n, n_startup_trials=s.n_startup_trials)


def open_search(path: str | Path, results: str | Path | None = None) -> tuple[SearchFile, Path, Any]:
    """The validated search, its folder and its Optuna study (created, or rebuilt from the points)."""
    optuna = _optuna()
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    search = load_search(path)
    out = study_folder(path, search, results)
    out.mkdir(parents=True, exist_ok=True)
    fresh = not (out / JOURNAL).is_file()
    storage = JournalStorage(JournalFileBackend(str(out / JOURNAL)))
    study = optuna.create_study(
        study_name=search.name,
        storage=storage,
        load_if_exists=True,
        direction=search.search.objective.direction,
    )
    if fresh:
        _rebuild(study, out)
    return search, out, study


def _rebuild(study: Any, out: Path) -> None:
    """Refill a new journal from the point records (finished and pruned points, in number order)."""
    optuna = _optuna()
    from optuna.distributions import json_to_distribution

    for rec in read_points(out):
        if rec["state"] not in ("complete", "pruned"):
            continue
        study.add_trial(
            optuna.trial.create_trial(
                params=rec["params"],
                distributions={
                    k: json_to_distribution(json.dumps(v)) for k, v in rec["distributions"].items()
                },
                value=rec["value"] if rec["state"] == "complete" else None,
                intermediate_values={int(k): v for k, v in rec["intermediate"].items()},
                state=optuna.trial.TrialState.COMPLETE
                if rec["state"] == "complete"
                else optuna.trial.TrialState.PRUNED,
            )
        )


def _point_job(
    search: SearchFile, path: Path, out: Path, trial: Any, params: dict[str, Any], commit: str | None
) -> Job:
    name = f"t{trial.number:04d}"
    trials = point_trials(search, path, name, params)
    leaves = [search.search.objective.leaf] if search.search.objective.leaf else list(trials[0].leaves)
    return {
        "number": trial.number,
        "trial_id": trial._trial_id,
        "name": name,
        "params": params,
        "journal": str((out / JOURNAL).absolute()),
        "study_name": search.name,
        "out": str(out.absolute()),
        "pruner": search.search.pruner.model_dump(),
        "window": trials[0].window,
        "T": trials[0].config.train.meta_steps,
        "leaves": leaves,
        "learning_roots": list(trials[0].roots),
        "seeds": [make_job(t, out, commit) for t in trials],
    }


def _finish(
    search: SearchFile, study: Any, out: Path, job: Job, result: dict[str, Any], log: Callable[[str], None]
) -> None:
    """Write a returned point's seed trials and record, and tell Optuna its value or that it was pruned."""
    optuna = _optuna()
    per_seed = []
    for r in result["results"]:
        if r["csv"] is not None:
            write_trial(out, r["summary"], r["csv"])
        per_seed.append(objective_value(r["summary"], search.search.objective))
    state, value = result["state"], None
    if state == "complete":
        numbers = [v for v in per_seed if v is not None and not math.isnan(v)]
        if len(numbers) < len(per_seed):
            state = "failed"
            result["why"] = "the objective's window holds no meta-step"
        else:
            value = sum(numbers) / len(numbers)
    frozen = study._storage.get_trial(job["trial_id"])
    record = {
        "number": job["number"],
        "state": state,
        "value": value,
        "per_seed": per_seed,
        "why": result["why"],
        "params": job["params"],
        "distributions": {
            k: json.loads(optuna.distributions.distribution_to_json(d))
            for k, d in frozen.distributions.items()
        },
        "intermediate": {str(k): v for k, v in sorted(frozen.intermediate_values.items())},
        "seeds": [s["id"] for s in job["seeds"]],
    }
    (out / "points").mkdir(exist_ok=True)
    (out / "points" / f"{job['name']}.json").write_text(json.dumps(record, indent=1) + "\n")
    write_points(out)  # the committed record of the points, as trials.csv is of their seed trials
    record_trials(out)
    tell = {"complete": optuna.trial.TrialState.COMPLETE, "pruned": optuna.trial.TrialState.PRUNED}
    study.tell(job["number"], value, state=tell.get(state, optuna.trial.TrialState.FAIL))
    shown = f"{value:.2f}" if value is not None else result["why"]
    log(f"  point {job['number']} {state}: {shown}  {job['params']}")


def tune(
    path: str | Path,
    *,
    workers: int = 2,
    ray: bool = False,
    address: str | None = None,
    results: str | Path | None = None,
    n_trials: int | None = None,
    log: Callable[[str], None] = print,
) -> tuple[Path, Any]:
    """Run (or continue) a search up to ``n_trials`` points; (its folder, the Optuna study)."""
    optuna = _optuna()
    path = Path(path)
    search, out, study = open_search(path, results)
    total = n_trials if n_trials is not None else search.search.n_trials
    prepare(out)
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    commit = git_commit(project_root(path))
    space = search.search.space
    ended = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED, optuna.trial.TrialState.FAIL)
    stale = [t for t in study.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.RUNNING]
    n_done = len(study.get_trials(deepcopy=False, states=ended))
    log(f"search {search.name}: {n_done} of {total} points done, {len(stale)} to resume, in {out}")
    pool = _pool(workers, ray, address)
    pending = 0
    try:
        while True:
            n_done = len(study.get_trials(deepcopy=False, states=ended))
            while pending < max(1, workers):
                if stale:
                    t = stale.pop(0)
                    job = _point_job(search, path, out, t, dict(t.params), commit)
                elif n_done + pending < total:
                    study.sampler = _sampler(search, len(study.get_trials(deepcopy=False)))
                    t = study.ask()
                    job = _point_job(
                        search, path, out, t, {k: d.suggest(t, k) for k, d in space.items()}, commit
                    )
                else:
                    break
                pool.submit(job)
                pending += 1
            if not pending:
                break
            job, get = pool.next()
            pending -= 1
            try:
                result = get()
            except Exception as err:  # one point's failure must not stop the search
                msg = f"{type(err).__name__}: {err}".splitlines()[0]
                if "TrialBusy" in msg:
                    log(f"  point {job['number']} is being trained by another process: left to it")
                    continue
                result = {"state": "failed", "results": [], "why": msg}
            _finish(search, study, out, job, result, log)
    finally:
        pool.close()
    write_tune_report(search, out, study)
    return out, study


def _pool(workers: int, ray: bool, address: str | None) -> Any:
    if ray or address:
        from rein2_tiers.study.tune_ray import RayPool

        return RayPool(run_point, workers, address)
    if workers <= 0:
        return _InProcess()
    return _Processes(workers)


class _InProcess:
    """For debugging and tests: each point in this process."""

    def __init__(self) -> None:
        self.jobs: list[Job] = []

    def submit(self, job: Job) -> None:
        self.jobs.append(job)

    def next(self) -> tuple[Job, Callable[[], dict[str, Any]]]:
        job = self.jobs.pop(0)
        return job, lambda: run_point(job)

    def close(self) -> None:
        pass


class _Processes:
    """Points in spawned processes, which stop when this one dies (``runner._stop_with_parent``)."""

    def __init__(self, workers: int) -> None:
        self.pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=mp.get_context("spawn"),
            initializer=_stop_with_parent,
            initargs=(os.getpid(),),
        )
        self.pending: dict[Future[dict[str, Any]], Job] = {}

    def submit(self, job: Job) -> None:
        self.pending[self.pool.submit(in_worker, run_point, job)] = job

    def next(self) -> tuple[Job, Callable[[], dict[str, Any]]]:
        finished, _ = wait(self.pending, return_when=FIRST_COMPLETED)
        fut = next(iter(finished))
        return self.pending.pop(fut), fut.result

    def close(self) -> None:
        for fut in self.pending:
            fut.cancel()
        self.pool.shutdown(wait=True, cancel_futures=True)
