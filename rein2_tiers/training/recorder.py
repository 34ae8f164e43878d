"""Per-meta-step recording: scores, best agents, inner steps, CSV/TensorBoard, progress bar.

:class:`MetaStepLog` holds the run's counters and writers; :class:`Recorder` is the SB3
``BaseCallback`` that feeds it from each step's ``infos``/``rewards``, whichever env the node
trains on (its ``OuterEnv``, an ``OuterVecEnv``, or the factory through ``AgentEnv``, whose
``info["nodes"]`` carries every meta-learner's step). Recording happens here, never inside an env.
"""

from __future__ import annotations

import csv
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import (
    CSVOutputFormat,
    Logger,
    TensorBoardOutputFormat,
    configure,
    filter_excluded_keys,
)
from torch.utils.tensorboard import SummaryWriter

from rein2_tiers.evaluation.base import Backend
from rein2_tiers.evaluation.prefetch import PrefetchBackend
from rein2_tiers.hierarchy import is_leaf, leaves, roots
from rein2_tiers.rundir import open_new
from rein2_tiers.training.tracker import BestTracker

NodeSteps = dict[str, dict[str, Any]]
"""Per meta-learner node: its outer env's step info plus ``reward``."""


def csv_columns(graph: nx.DiGraph) -> list[str]:
    """``meta_step``, ``inner_steps``, then every node's columns, sorted: two runs diff clean."""
    per_node = []
    for node in graph.nodes:
        keys = ("best", "inner_steps", "score") if is_leaf(graph, node) else ("inner_steps", "reward")
        per_node += [f"{node}/{k}" for k in keys]
    return ["meta_step", "inner_steps", *sorted(per_node)]


class MetaStepCSV:
    """``meta_steps/progress.csv`` with a fixed column order, continuing a restored file."""

    def __init__(self, path: Path, columns: list[str], restored: str | None = None) -> None:
        path.parent.mkdir(exist_ok=True)
        self.columns = columns
        self._file = open_new(path)  # never through a symbolic link planted in the run directory
        self._writer = csv.DictWriter(self._file, columns, lineterminator="\n")  # csv's default is \r\n
        if restored:
            self._file.write(restored)
        else:
            self._writer.writeheader()  # quoted like the rows: a column name is never split

    def write(self, row: dict[str, Any]) -> None:
        self._writer.writerow(row)
        self._file.flush()

    def close(self) -> None:
        self._file.close()


class MetaStepLog:
    """The run's per-meta-step record: counters, best-agent trackers and the outputs."""

    def __init__(
        self,
        graph: nx.DiGraph,
        trackers: dict[str, BestTracker],
        backend: Backend,
        csv_file: MetaStepCSV,
        logger: Logger | None = None,
        on_row: Callable[[MetaStepLog, int], None] | None = None,
    ) -> None:
        self.graph, self.trackers, self.backend = graph, trackers, backend
        self.csv, self.logger, self.on_row = csv_file, logger, on_row
        self._roots = roots(graph)
        self.meta_steps = 0
        self.inner_steps = 0
        self.node_steps = dict.fromkeys(graph.nodes, 0)  # cumulative, per node's subtree
        self.rewards: dict[str, list[float]] = {n: [] for n in graph.nodes if not is_leaf(graph, n)}
        self.stop_at: int | None = None
        self.started, self.elapsed_before = time.time(), 0.0

    @property
    def done(self) -> bool:
        return self.stop_at is not None and self.meta_steps >= self.stop_at

    def record(self, steps: list[NodeSteps]) -> dict[str, float]:
        """One SB3 step: one :data:`NodeSteps` per SB3 env copy (each copy's step is a meta-step).

        Offers every generated leaf to its tracker and writes one row (means over the copies).
        Returns each node's mean reward of this step.
        """
        self.meta_steps += len(steps)
        self.inner_steps += sum(int(s[r]["inner_steps"]) for s in steps for r in self._roots if r in s)
        row: dict[str, Any] = {"meta_step": self.meta_steps, "inner_steps": self.inner_steps}
        means: dict[str, float] = {}
        for node in steps[0]:
            infos = [s[node] for s in steps]
            self.node_steps[node] += sum(int(info["inner_steps"]) for info in infos)
            means[node] = float(np.mean([info["reward"] for info in infos]))
            self.rewards[node].append(means[node])
            row[f"{node}/reward"] = means[node]
            row[f"{node}/inner_steps"] = self.node_steps[node]
            for leaf in infos[0]["generated"]:
                tracker = self.trackers[leaf]
                for info in infos:
                    if info.get("own_task", True):  # a conditioned top's other tasks are not this leaf's
                        tracker.offer(self.backend, info["generated"][leaf], info["scores"][leaf])
                    self.node_steps[leaf] += int(info["child_steps"][leaf])
                row[f"{leaf}/score"] = float(np.mean([info["scores"][leaf] for info in infos]))
                row[f"{leaf}/best"] = tracker.best_score
                row[f"{leaf}/inner_steps"] = self.node_steps[leaf]
                if isinstance(self.backend, PrefetchBackend):  # the next step's certain re-checks
                    self.backend.expect(leaf, tracker.upcoming_rechecks(len(infos)))
        self.csv.write(row)
        if self.logger is not None:
            for key, value in row.items():
                if key != "meta_step":
                    self.logger.record(key, value)
            self.logger.dump(self.meta_steps)
        if self.on_row is not None:
            self.on_row(self, len(steps))
        return means

    def elapsed(self) -> float:
        """Wall time of the run in seconds, over every resumed part."""
        return self.elapsed_before + time.time() - self.started

    def summary(self) -> str:
        """One short line for the console: progress, inner steps and each leaf's best score."""
        best = ", ".join(f"{leaf} best {t.best_score:.1f}" for leaf, t in self.trackers.items())
        return f"meta-step {self.meta_steps}: {self.inner_steps} inner steps; {best}"

    def state(self) -> dict[str, Any]:
        return {
            "meta_steps": self.meta_steps,
            "inner_steps": self.inner_steps,
            "node_steps": dict(self.node_steps),
            "rewards": {n: list(r) for n, r in self.rewards.items()},
            "elapsed": self.elapsed(),
        }

    def load_state(self, state: dict[str, Any]) -> None:
        self.meta_steps = int(state["meta_steps"])
        self.inner_steps = int(state["inner_steps"])
        self.node_steps = {n: int(v) for n, v in state["node_steps"].items()}
        self.rewards = {n: [float(x) for x in r] for n, r in state.get("rewards", {}).items()} or self.rewards
        self.elapsed_before = float(state.get("elapsed", 0.0))

    def close(self) -> None:
        self.csv.close()
        if self.logger is not None:
            self.logger.close()


class Recorder(BaseCallback):
    """Feeds :class:`MetaStepLog` after every env step of ``node``'s ``learn()``; stops at ``stop_at``.

    Also records ``rein2/*`` keys (meta-step, reward, inner steps, best scores) into the node's
    own SB3 logger, so they land in the rollout row of the model that is learning.
    """

    def __init__(self, node: str, log: MetaStepLog) -> None:
        super().__init__()
        self.node, self.log = node, log

    def _on_step(self) -> bool:
        steps = [info.get("nodes") or {self.node: info} for info in self.locals["infos"]]
        means = self.log.record(steps)
        self.logger.record("rein2/meta_step", self.log.meta_steps)
        self.logger.record("rein2/reward", means[self.node])
        self.logger.record("rein2/inner_steps", self.log.inner_steps)
        for leaf, tracker in self.log.trackers.items():
            self.logger.record(f"rein2/{leaf}_best", tracker.best_score)
        return not self.log.done or _rollout_complete(self.locals)


def _rollout_complete(local: dict[str, Any]) -> bool:
    """Whether this step completes an on-policy rollout (``collect_rollouts``' own locals).

    At the target the run stops at once, except on a rollout's last step: then SB3 trains on
    the complete rollout and ``learn()`` ends by itself (its total is a whole number of rollouts).
    """
    n_steps, n_rollout_steps = local.get("n_steps"), local.get("n_rollout_steps")
    return n_steps is not None and n_rollout_steps is not None and n_steps + 1 == n_rollout_steps


class StopWith(BaseCallback):
    """For the other agents of a simultaneous factory: log ``node``'s reward, stop with the run.

    The first agent's :class:`Recorder` has already counted the factory step when this runs.
    """

    def __init__(self, node: str, log: MetaStepLog) -> None:
        super().__init__()
        self.node, self.log = node, log

    def _on_step(self) -> bool:
        self.logger.record("rein2/meta_step", self.log.meta_steps)
        self.logger.record(
            "rein2/reward",
            float(np.mean([info["nodes"][self.node]["reward"] for info in self.locals["infos"]])),
        )
        return not self.log.done or _rollout_complete(self.locals)


class UserCallbacks(CallbackList):
    """A node's own callbacks; remembers when one asks to stop, so the run ends there (SB3's way:
    ``StopTrainingOnRewardThreshold`` and friends return False) instead of the loop restarting
    ``learn()`` for the rest of its meta-steps."""

    stopped = False

    def _on_step(self) -> bool:
        go = super()._on_step()
        self.stopped = self.stopped or not go
        return go


class ConsoleProgress:
    """A progress bar over meta-steps plus a summary line every ``every`` seconds (quiet output)."""

    def __init__(self, total: int, done: int, *, bar: bool, every: float = 5.0) -> None:
        self.every, self._last = every, time.monotonic()
        self._bar = _progress_bar(total, done) if bar else None

    def __call__(self, log: MetaStepLog, steps: int) -> None:
        if self._bar is not None:
            self._bar.update(steps)
        now = time.monotonic()
        if self.every > 0 and now - self._last >= self.every:
            self._last = now
            print(log.summary(), flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _progress_bar(total: int, done: int) -> Any:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from tqdm.rich import tqdm

        return tqdm(total=total, initial=done, desc="meta-steps", unit="step")


def leaf_trackers(graph: nx.DiGraph, make: Callable[[str], BestTracker]) -> dict[str, BestTracker]:
    return {leaf: make(leaf) for leaf in leaves(graph)}


TENSORBOARD_FLUSH_EVERY = 5.0
"""Seconds between TensorBoard flushes (SB3 flushes on every dump: once per meta-step here, and
each flush waits for the event writer's thread). Checkpoints and ``close`` flush at once."""


class ThrottledFlush:
    """A ``SummaryWriter.flush`` that runs at most every ``every`` seconds, unless ``force``d."""

    def __init__(self, flush: Callable[[], None], every: float = TENSORBOARD_FLUSH_EVERY) -> None:
        self._flush, self.every, self._last = flush, every, time.monotonic()

    def __call__(self) -> None:
        if time.monotonic() - self._last >= self.every:
            self.force()

    def force(self) -> None:
        self._last = time.monotonic()
        self._flush()


def flush_tensorboard(loggers: list[Logger | None]) -> None:
    """Flush the throttled TensorBoard writers of ``loggers`` now (at a checkpoint)."""
    for logger in loggers:
        for fmt in logger.output_formats if logger is not None else []:
            flush = getattr(getattr(fmt, "writer", None), "flush", None)
            if isinstance(flush, ThrottledFlush):
                flush.force()


def _after_existing_event_files(folder: Path) -> None:
    """Wait (at most a second) until a new event file's name sorts after every file in ``folder``.

    TensorBoard reads a folder's event files in name order, and a name starts with the whole second
    the writer was made in: a run killed within the same second as its resume would otherwise be read
    after the resumed file's purge marker, and its purged events would show again.
    """
    names = (p.name.split(".") for p in folder.glob("events.out.tfevents.*"))
    latest = max((int(parts[3]) for parts in names if len(parts) > 4 and parts[3].isdigit()), default=0)
    while int(time.time()) <= latest:
        time.sleep(0.02)


NOT_IN_CSV = ("time/fps", "time/time_elapsed", "time/iterations")
"""SB3 keys that are not the run's, so not in its CSV (stdout and TensorBoard keep them): the
wall clock, and ``time/iterations``, which SB3 counts per ``learn()`` call (so it restarts when a
run resumes, and at every factory block); ``time/total_timesteps`` is the run's count."""


class RunCSV(CSVOutputFormat):
    """SB3's CSV output, written alike by every process, so one run gives one file, byte for byte.

    New columns go in sorted order (SB3 adds them in set order, which ``PYTHONHASHSEED`` shuffles
    per process) and the :data:`NOT_IN_CSV` keys are left out: the API and the CLI, a resumed run
    and an uninterrupted one write the same bytes.
    """

    def write(
        self, key_values: dict[str, Any], key_excluded: dict[str, tuple[str, ...]], step: int = 0
    ) -> None:
        kept = filter_excluded_keys(key_values, key_excluded, "csv")
        kept = {k: v for k, v in kept.items() if k not in NOT_IN_CSV}
        new = sorted(set(kept) - set(self.keys))
        if new:  # as SB3 does: a wider header, and the earlier rows padded with empty cells
            self.file.seek(0)
            lines = self.file.readlines()
            self.keys.extend(new)
            self.file.seek(0)
            self.file.write(",".join(self.keys) + "\n")
            self.file.writelines(line[:-1] + self.separator * len(new) + "\n" for line in lines[1:])
        super().write(kept, {}, step)  # no new key left: SB3 writes the row in self.keys' order


def sb3_logger(folder: Path, formats: list[str], restored_csv: str | None, step: int) -> Logger:
    """An SB3 logger that continues a resumed run: CSV rows restored, later TensorBoard events purged.

    TensorBoard flushes are throttled (:class:`ThrottledFlush`): the same events, fewer waits.
    """
    logger = configure(str(folder), formats)
    for i, fmt in enumerate(logger.output_formats):
        if isinstance(fmt, CSVOutputFormat):
            fmt.close()  # the same file, opened afresh by the writer that keeps it reproducible
            logger.output_formats[i] = fmt = RunCSV(fmt.file.name)
    for fmt in logger.output_formats:
        if isinstance(fmt, CSVOutputFormat) and restored_csv:
            fmt.file.write(restored_csv)
            fmt.file.flush()
            fmt.keys = restored_csv.splitlines()[0].split(",")
        elif isinstance(fmt, TensorBoardOutputFormat):
            if step > 0:
                # Events logged after the checkpoint by the killed run would show twice otherwise.
                fmt.writer.close()
                _after_existing_event_files(folder)
                fmt.writer = SummaryWriter(log_dir=str(folder), purge_step=step + 1)
            fmt.writer.flush = ThrottledFlush(fmt.writer.flush)  # type: ignore[method-assign]
    return logger
