"""One sampled point of a search, in a worker: its tuning seeds trained in turn, watched by the pruner.

The worker opens the search's Optuna study from its journal file (on a cluster: the shared study
folder) and reports the trailing-window score to it every ``pruner.every`` meta-steps from an SB3
callback on the root learners; when the pruner says so, the callback raises ``TrialPruned``, which
stops the seed's training (its run directory is left as it is). Seeds whose trial JSON is finished
are read, not retrained; an unfinished one resumes from its checkpoint (``runner.run_trial``).
Everything in and out is plain JSON-able data, so the same function is a process or a Ray task.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from rein2_tiers.study.format import read_progress
from rein2_tiers.study.metrics import window_mask
from rein2_tiers.study.record import load_summary


def trailing_score(csv_path: Path, leaves: list[str], window: int) -> tuple[int, float] | None:
    """(last meta-step m, mean generated score over (m - window, m] of ``leaves``) from a run's log."""
    if not csv_path.is_file():
        return None
    cols = read_progress(csv_path)
    if not len(cols.get("meta_step", [])):
        return None
    m = int(cols["meta_step"][-1])
    _, _, mask = window_mask(cols["meta_step"], m, window, "trailing")
    scores = [float(np.nanmean(cols[f"{leaf}/score"][mask])) for leaf in leaves]
    return m, float(np.mean(scores))


def open_optuna(job: dict[str, Any]) -> Any:
    """The search's Optuna study (its journal file), with its pruner; no sampling happens here."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    p = job["pruner"]
    pruner = (
        optuna.pruners.MedianPruner(
            n_startup_trials=p["n_startup_trials"], n_warmup_steps=p["n_warmup_steps"]
        )
        if p["name"] == "median"
        else optuna.pruners.NopPruner()
    )
    storage = JournalStorage(JournalFileBackend(job["journal"]))
    return optuna.load_study(study_name=job["study_name"], storage=storage, pruner=pruner)


class PruneCallback(BaseCallback):
    """Every ``every`` steps: report the trailing score to the trial; raise TrialPruned when told."""

    def __init__(self, trial: Any, job: dict[str, Any], csv_path: Path, offset: int, done: list[float]):
        super().__init__()
        self.trial, self.csv_path, self.offset, self.done = trial, csv_path, offset, done
        self.every, self.window, self.leaves = job["pruner"]["every"], job["window"], job["leaves"]
        self.next = self.every
        self.total = job["T"] * len(job["seeds"])

    def _on_step(self) -> bool:
        if self.n_calls % self.every:
            return True
        now = trailing_score(self.csv_path, self.leaves, self.window)
        if now is None or now[0] < self.next:
            return True
        m, score = now
        self.next = (m // self.every + 1) * self.every
        with warnings.catch_warnings():  # a resumed trial reports some steps again: Optuna keeps the first
            warnings.simplefilter("ignore")
            self.trial.report(float(np.mean([*self.done, score])), self.offset + m)
        if self.offset + m < self.total and self.trial.should_prune():  # the last report only records
            import optuna

            raise optuna.TrialPruned(f"pruned at meta-step {m} of seed {len(self.done)}")
        return True


def run_point(job: dict[str, Any]) -> dict[str, Any]:
    """Train one point's seeds (``job['seeds']``: runner jobs); state, per-seed results, last step."""
    import optuna

    from rein2_tiers.study.runner import run_trial

    study = open_optuna(job)
    trial = optuna.Trial(study, job["trial_id"])
    out = Path(job["out"])
    done: list[float] = []
    results: list[dict[str, Any]] = []
    for i, seed_job in enumerate(job["seeds"]):
        finished = load_summary(out, seed_job["id"])  # its JSON, or its row of trials.csv
        run_dir = Path(seed_job["run_dir"])
        if finished.get("config_hash") == seed_job["config_hash"]:
            results.append({"summary": finished, "csv": None})
        else:
            roots = {
                r: PruneCallback(trial, job, run_dir / "meta_steps" / "progress.csv", i * job["T"], done)
                for r in job["learning_roots"]
            }
            try:
                results.append(run_trial(seed_job, roots))
            except optuna.TrialPruned as err:
                return {"state": "pruned", "results": results, "why": str(err)}
        last = trailing_score(run_dir / "meta_steps" / "progress.csv", job["leaves"], job["window"])
        done.append(last[1] if last is not None else float("nan"))
    return {"state": "complete", "results": results, "why": None}
