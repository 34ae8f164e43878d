"""The ``search:`` section of a study file: what ``rein2 study tune`` samples, scores and prunes.

A search file is a study file with one ``trials`` entry (its config, tuning seeds, meta-steps,
snapshots and window) and a ``search`` section; every key is checked, like a study's:

    name: cartpole_tune
    trials:
      - config: configs/tiny_two_tier.yaml
        seeds: [0, 1]                 # the tuning seeds: every sampled point trains on each
        meta_steps: 40
        snapshots: [40]
        window: 10
        window_kind: trailing
    search:
      n_trials: 20                    # the search's total; a rerun continues up to it
      space:                          # dotted overrides (as in variants) -> a distribution
        nodes.meta.learner.kwargs.learning_rate: {float: [1.0e-4, 3.0e-2], log: true}
        nodes.meta.outer.action_scale: {float: [0.5, 2.0]}
        nodes.meta.learner.kwargs.n_steps:  # also: more paths that take the same value
          {categorical: [4, 8, 16], also: [nodes.meta.learner.kwargs.batch_size]}
        nodes.meta.outer.observation: {categorical: [difference, zeros]}
      objective: {metric: score, snapshot: 40, direction: maximize}
      sampler: {name: tpe, seed: 0, n_startup_trials: 5}
      pruner: {name: median, n_startup_trials: 2, n_warmup_steps: 0, every: 10}

The objective of a sampled point is the mean over the tuning seeds of a number each trial's JSON
already holds: ``score`` (the generated score at ``snapshot`` in the entry's window), ``prepared``
(the prepared agent's evaluation) or ``last_quarter`` (the mean score over the run's last quarter);
of one ``leaf``, or the mean over the leaves. While a point trains, every ``pruner.every``
meta-steps it reports the generated score over the trailing ``window`` (averaged with the seeds
already done) to the pruner, which may stop it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, model_validator

from rein2_tiers.config.load import load_yaml_file
from rein2_tiers.errors import ConfigError
from rein2_tiers.study.schema import StudyFile, TrialGroup, _loc, _Strict
from rein2_tiers.study.trials import Trial, build_trials


class Dimension(_Strict):
    """One searched override: exactly one of ``float``, ``int`` ([low, high]) or ``categorical``."""

    float_: list[float] | None = Field(default=None, alias="float", min_length=2, max_length=2)
    int_: list[int] | None = Field(default=None, alias="int", min_length=2, max_length=2)
    categorical: list[Any] | None = Field(default=None, min_length=1)
    log: bool = False
    step: float | None = Field(default=None, gt=0)
    also: list[str] = Field(default_factory=list, description="more dotted paths given the same value")

    @model_validator(mode="after")
    def _one_kind(self) -> Dimension:
        kinds = [k for k in ("float_", "int_", "categorical") if getattr(self, k) is not None]
        if len(kinds) != 1:
            raise ValueError("give exactly one of float: [low, high], int: [low, high] or categorical: [...]")
        bounds = self.float_ or self.int_
        if bounds is not None and not bounds[0] < bounds[1]:
            raise ValueError(f"low must be below high, got {bounds}")
        if self.log and (bounds is None or bounds[0] <= 0):
            raise ValueError("log needs a numeric range with low > 0")
        if self.log and self.step is not None:
            raise ValueError("log and step do not go together (Optuna)")
        return self

    def suggest(self, trial: Any, name: str) -> Any:
        """Sample this dimension from an ``optuna.Trial`` (the dotted path is the parameter name)."""
        if self.float_ is not None:
            return trial.suggest_float(name, *self.float_, log=self.log, step=self.step)
        if self.int_ is not None:
            return trial.suggest_int(name, *self.int_, log=self.log, step=int(self.step or 1))
        return trial.suggest_categorical(name, self.categorical)

    def example(self) -> Any:
        """A value inside the range: the config is checked with it before anything trains."""
        return (self.float_ or self.int_ or self.categorical or [None])[0]


class Objective(_Strict):
    metric: Literal["score", "prepared", "last_quarter"] = "score"
    snapshot: int | None = Field(default=None, ge=1, description="default: the entry's last snapshot")
    leaf: str | None = Field(default=None, description="default: the mean over the leaves")
    direction: Literal["maximize", "minimize"] = "maximize"


class Sampler(_Strict):
    name: Literal["tpe", "random"] = "tpe"
    seed: int = Field(default=0, ge=0)
    n_startup_trials: int = Field(default=10, ge=0)


class Pruner(_Strict):
    name: Literal["median", "none"] = "median"
    n_startup_trials: int = Field(default=5, ge=0)
    n_warmup_steps: int = Field(default=0, ge=0, description="meta-steps (summed over seeds) never pruned")
    every: int = Field(default=50, ge=1, description="meta-steps between reports to the pruner")


class Search(_Strict):
    n_trials: int = Field(ge=1)
    space: dict[str, Dimension] = Field(min_length=1)
    objective: Objective = Field(default_factory=Objective)
    sampler: Sampler = Field(default_factory=Sampler)
    pruner: Pruner = Field(default_factory=Pruner)


class SearchFile(StudyFile):
    """A study file with one ``trials`` entry and a ``search`` section."""

    search: Search

    @model_validator(mode="after")
    def _one_entry(self) -> SearchFile:
        if len(self.trials) != 1:
            raise ValueError("a search has exactly one trials entry (its config and tuning seeds)")
        if set(self.trials[0].variants) != {"base"} or self.trials[0].variants["base"]:
            raise ValueError("a search's trials entry has no variants: the search space makes them")
        return self

    @property
    def group(self) -> TrialGroup:
        return self.trials[0]


def load_search(path: str | Path) -> SearchFile:
    """Read and validate a search file; every error is one ConfigError naming the key."""
    path = Path(path)
    data = load_yaml_file(path, "search file")
    if not isinstance(data, dict) or "search" not in data:
        raise ConfigError(str(path), "a search file is a study file with a search: section")
    try:
        search = SearchFile.model_validate(data)
    except ValidationError as err:
        errors = err.errors()  # an unknown key first: it explains the missing one beside it
        first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
        msg = "unknown key" if first["type"] == "extra_forbidden" else first["msg"]
        loc = _loc([p for p in first["loc"] if p not in ("function-after[_one_kind(), Dimension]",)])
        raise ConfigError(f"{path}: {loc}", msg.removeprefix("Value error, ")) from None
    point_trials(search, path, "check", {k: d.example() for k, d in search.search.space.items()})
    return search


def point_trials(search: SearchFile, path: str | Path, name: str, params: dict[str, Any]) -> list[Trial]:
    """The study trials (one per tuning seed) of one sampled point, as variant ``name``."""
    overrides = dict(params)
    for key, dim in search.search.space.items():
        overrides.update({also: params[key] for also in dim.also if key in params})
    group = search.group.model_copy(update={"variants": {name: overrides}})
    study = StudyFile.model_construct(
        name=search.name, description=search.description, factory_report=False, trials=[group]
    )
    trials = build_trials(study, path)
    obj = search.search.objective
    t = trials[0]
    if obj.snapshot is not None and obj.metric == "score" and obj.snapshot not in t.snapshots:
        raise ConfigError(
            f"{path}: search.objective.snapshot", f"{obj.snapshot} is not in {list(t.snapshots)}"
        )
    if obj.leaf is not None and obj.leaf not in t.leaves:
        raise ConfigError(
            f"{path}: search.objective.leaf", f"no leaf {obj.leaf!r}; leaves: {sorted(t.leaves)}"
        )
    return trials


def objective_value(summary: dict[str, Any], objective: Objective) -> float | None:
    """One trial's objective from its JSON summary (None when its window holds no meta-step)."""
    values = []
    for leaf, entry in summary["leaves"].items():
        if objective.leaf is not None and leaf != objective.leaf:
            continue
        if objective.metric == "prepared":
            values.append(entry["prepared"]["mean"])
        elif objective.metric == "last_quarter":
            values.append(entry["quarters"]["last"])
        else:
            t = objective.snapshot or summary["snapshots"][-1]
            values.append(next(s["score"] for s in entry["snapshots"] if s["meta_step"] == t))
    if any(v is None for v in values) or not values:
        return None
    return float(sum(values) / len(values))
