"""``race()``: every task x contestant x seed, one referee each; per-seed JSON + curve, a compact CSV.

Accounting, the same for every contestant: ``confirmed_env_steps`` are the contestant's own env
steps at its first confirmed solver (SB3 ``num_timesteps``; every CMA-ES candidate episode; every
REIN-2 screening and re-check episode); ``confirmed_charged_steps`` adds the referee's 10-episode
checkpoints before it (what a factory pays as its own screening); ``all_in_env_steps`` adds the
100-episode confirmations too. A finished (task, contestant, seed) is skipped on rerun unless it
was cut short by a smaller budget.
"""

from __future__ import annotations

import csv
import json
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import torch

from rein2_tiers.errors import Rein2Error
from rein2_tiers.race.cmaes import SETTINGS, cmaes_run
from rein2_tiers.race.contestants import Contestant
from rein2_tiers.race.dr import dr_model_path
from rein2_tiers.race.referee import Referee
from rein2_tiers.race.rein2 import rein2_run
from rein2_tiers.race.sb3 import drppo_zero_run, sb3_run
from rein2_tiers.race.task import Task

CSV_COLUMNS = (
    "env", "env_id", "algo", "seed", "budget", "every", "threshold", "confirmed_env_steps",
    "confirmed_charged_steps", "all_in_env_steps", "first_hit_env_steps", "env_steps_used",
    "check_steps", "confirm_steps", "final_score_10", "wall_seconds",
)  # fmt: skip
"""Columns of ``results.csv``: one row per (task, contestant, seed)."""


def with_ending(stem: Path, ending: str) -> Path:
    """``stem`` + ``ending`` (``with_suffix`` would cut a contestant name such as ``w0.2`` at its dot)."""
    return stem.with_name(stem.name + ending)


def result_stem(out: Path, task: Task, contestant: str, seed: int) -> Path:
    return out / task.name / f"{contestant}_seed{seed}"


def finished(stem: Path, budget: int) -> bool:
    """Whether a result exists that this budget would not change (solved, or run at least as long)."""
    path = with_ending(stem, ".json")
    if not path.is_file():
        return False
    result = json.loads(path.read_text())
    return result["confirmed_env_steps"] is not None or result["budget"] >= budget


def _play(
    c: Contestant, task: Task, seed: int, budget: int, referee: Referee, dr_model: Path | None
) -> tuple[int, dict[str, Any]]:
    if c.kind in SETTINGS:
        return cmaes_run(task, seed, budget, referee, SETTINGS[c.kind])
    if c.kind == "rein2":
        assert c.config is not None
        return rein2_run(c.config, task, seed, budget, referee)
    if c.kind in ("drppo_zero", "drppo_ft"):
        path = dr_model_path(task, seed, dr_model)
        trained = path.with_suffix(".json")
        steps = json.loads(trained.read_text()).get("env_steps_used") if trained.is_file() else None
        referee.extra.update(dr_model=str(path), dr_pretrain_steps=steps)
        if c.kind == "drppo_zero":
            return drppo_zero_run(path, task, referee)
        return sb3_run("ppo", task, seed, budget, referee, init=path)
    return sb3_run(c.kind, task, seed, budget, referee)


def race_one(
    contestant: Contestant,
    task: Task,
    seed: int,
    budget: int,
    every: int,
    out: Path | None = None,
    verbose: bool = False,
    dr_model: Path | None = None,
) -> dict[str, Any]:
    """One contestant on one task with one seed; its JSON (+ curve CSV) under ``out/<task>/``."""
    torch.set_num_threads(1)
    log = f"{task.name} {contestant.name} seed {seed}:" if verbose else ""
    referee = Referee(task, seed, every, log=log)
    start = time.perf_counter()
    used, hp = _play(contestant, task, seed, budget, referee, dr_model)
    confirmed = referee.confirmed
    result = {
        "env": task.name,
        "env_id": task.env_id,
        "member": task.name if task.member else None,
        "kwargs": dict(task.kwargs),
        "algo": contestant.name,
        "seed": seed,
        "threshold": referee.threshold,
        "budget": budget,
        "every": every,
        "confirmed_env_steps": confirmed,
        "confirmed_charged_steps": None if confirmed is None else confirmed + referee.check_steps,
        "all_in_env_steps": None
        if confirmed is None
        else confirmed + referee.check_steps + referee.confirm_steps,
        "first_hit_env_steps": referee.first_hit,
        "env_steps_used": used,
        "check_steps": referee.check_steps,
        "confirm_steps": referee.confirm_steps,
        "confirmations": referee.confirmations,
        "final_score_10": referee.curve[-1][1] if referee.curve else None,
        "wall_seconds": round(time.perf_counter() - start, 1),
        "hyperparameters": hp,
        **referee.extra,
    }
    if out is not None:
        _write(result_stem(out, task, contestant.name, seed), result, referee.curve)
    return result


def _write(stem: Path, result: dict[str, Any], curve: list[tuple[int, float]]) -> None:
    stem.parent.mkdir(parents=True, exist_ok=True)
    with open(with_ending(stem, ".csv"), "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["env_steps", "score"])
        writer.writerows((s, round(m, 3)) for s, m in curve)
    tmp = with_ending(stem, ".json.tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(with_ending(stem, ".json"))  # the JSON is the "finished" marker: written last


def race(
    tasks: Sequence[Task],
    contestants: Sequence[Contestant],
    seeds: Sequence[int],
    budget: int,
    every: int,
    out: Path | None = None,
    *,
    workers: int = 1,
    verbose: bool = False,
    dr_model: Path | None = None,
    log: Callable[[str], None] = lambda _: None,
) -> list[dict[str, Any]]:
    """Every (task, contestant, seed); finished ones under ``out`` are read back, not rerun."""
    jobs = [(c, t, s) for t in tasks for c in contestants for s in seeds]
    results: dict[int, dict[str, Any]] = {}
    todo = []
    for i, (c, t, s) in enumerate(jobs):
        stem = result_stem(out, t, c.name, s) if out is not None else None
        if stem is not None and finished(stem, budget):
            results[i] = json.loads(with_ending(stem, ".json").read_text())
            log(f"{t.name} {c.name} seed {s}: finished, skipped")
        else:
            todo.append(i)
    args = [(*jobs[i], budget, every, out, verbose, dr_model) for i in todo]
    if max(1, min(workers, 2)) == 1:
        for i, a in zip(todo, args, strict=True):
            results[i] = race_one(*a)
            log(summary_line(results[i]))
    else:
        with ProcessPoolExecutor(max_workers=2) as pool:
            futures = [pool.submit(race_one, *a) for a in args]
            for i, future in zip(todo, futures, strict=True):
                results[i] = future.result()
                log(summary_line(results[i]))
    ordered = [results[i] for i in range(len(jobs))]
    if out is not None:
        write_csv(out / "results.csv", ordered)
    return ordered


def summary_line(r: dict[str, Any]) -> str:
    return (
        f"{r['env']} {r['algo']} seed {r['seed']}: confirmed {r['confirmed_env_steps']}, charged "
        f"{r['confirmed_charged_steps']}, {r['env_steps_used']} steps, {r['wall_seconds']} s"
    )


INT_COLUMNS = frozenset(
    ("seed", "budget", "every", "confirmed_env_steps", "confirmed_charged_steps", "all_in_env_steps",
     "first_hit_env_steps", "env_steps_used", "check_steps", "confirm_steps")
)  # fmt: skip
FLOAT_COLUMNS = frozenset(("threshold", "final_score_10", "wall_seconds"))


def read_csv(paths: Sequence[Path]) -> list[dict[str, Any]]:
    """The rows of one or more ``results.csv`` files, typed as :func:`race` returns them (an empty cell is
    ``None``): several seed sets pooled. A (task, contestant, seed) in two files is an error, not a
    double count."""
    rows: list[dict[str, Any]] = []
    seen: dict[tuple[str, str, int], Path] = {}
    for path in paths:
        try:
            with open(path, newline="") as f:
                raw = list(csv.DictReader(f))
        except OSError as err:
            raise Rein2Error(f"{path}: cannot read it ({err.strerror or err})") from None
        missing = sorted(set(CSV_COLUMNS) - set(raw[0] if raw else ()))
        if missing:
            raise Rein2Error(f"{path}: not a race's results.csv (no {', '.join(missing)})")
        for r in raw:
            try:
                row = {k: _typed(k, r[k]) for k in CSV_COLUMNS}
            except ValueError as err:
                raise Rein2Error(f"{path}: a bad number in {r['algo']} seed {r['seed']} ({err})") from None
            key = (row["env"], row["algo"], row["seed"])
            if key in seen:
                raise Rein2Error(f"{path}: {key[0]} {key[1]} seed {key[2]} is in {seen[key]} too")
            seen[key] = path
            rows.append(row)
    return rows


def _typed(column: str, text: str) -> Any:
    if column in INT_COLUMNS:
        return None if text == "" else int(text)
    if column in FLOAT_COLUMNS:
        return None if text == "" else float(text)
    return text


def write_csv(path: Path, results: Sequence[dict[str, Any]]) -> Path:
    """The compact per-seed table (``CSV_COLUMNS``): these rows, and the rows of other (task,
    contestant, seed) already in the file (races run one by one into one folder, as a study's)."""
    rows: dict[tuple[str, str, str], dict[str, Any]] = {}
    if path.is_file():
        with open(path, newline="") as f:
            rows = {(r["env"], r["algo"], r["seed"]): r for r in csv.DictReader(f)}
    for r in results:
        rows[(str(r["env"]), str(r["algo"]), str(r["seed"]))] = r
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_COLUMNS, extrasaction="ignore", lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows.values())
    tmp.replace(path)
    return path
