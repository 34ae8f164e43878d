"""The study file: configs x variants x seeds and what to report, validated before anything runs.

A study file (every key is checked; an unknown key or a wrong type is one error naming it):

    name: cartpole_obs              # results go to ./rein2_results/cartpole_obs/ (or --results DIR)
    record: ../results/cartpole_obs # optional: the committed results folder (its trials.csv, report.md)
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

An override is a dotted path into the config mapping (:mod:`rein2_tiers.study.overrides`).
``window_kind: trailing`` makes a snapshot t average ``(t - w, t]`` instead (no look-ahead);
``factory_report: true`` (top level) also writes ``factory_report.md`` and keeps the trained tops.
``record`` (relative to the study file) is the folder whose ``trials.csv`` is committed: without
``--results`` the study reads and writes there, so its recorded trials count as finished.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from rein2_tiers.config.load import load_yaml_file
from rein2_tiers.errors import ConfigError
from rein2_tiers.paper_values import paper_key, paper_keys
from rein2_tiers.study.metrics import WINDOW_KINDS, WindowKind

NAME = r"^[A-Za-z0-9_.+]+$"  # no '-' and no '/': trial ids stay unambiguous file names
MAX_TRIALS = 10_000
"""Trials in one study file (a trial is a training run): a larger grid is a typo, refused before it is
built (``study status`` of a million-trial grid printed nothing for minutes)."""


def check_grid(trials: int) -> None:
    """Refuse a grid of more than :data:`MAX_TRIALS` trials, before building it."""
    if trials > MAX_TRIALS:
        raise ValueError(f"{trials:,} trials; a study file holds at most {MAX_TRIALS:,} (split it)")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class TrialGroup(_Strict):
    """One entry of ``trials``: a config, its variants and seeds, and what to report."""

    config: str = Field(min_length=1, description="config YAML path")
    label: str | None = Field(default=None, pattern=NAME, description="trial-id prefix")
    seeds: list[int] = Field(min_length=1, description="one trial per seed and variant")
    variants: dict[str, dict[str, Any]] = Field(
        default_factory=lambda: {"base": dict[str, Any]()}, description="name -> {dotted.path: value}"
    )
    overrides: dict[str, Any] = Field(default_factory=dict, description="applied to every variant first")
    meta_steps: int | None = Field(default=None, ge=1, description="overrides train.meta_steps")
    snapshots: list[int] = Field(default_factory=list, description="meta-steps to report")
    window: int = Field(default=50, ge=1, description="meta-steps averaged around a snapshot")
    window_kind: WindowKind = Field(default="centred", description=f"one of {WINDOW_KINDS}")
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
            if not re.match(NAME, name):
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

    name: str = Field(pattern=NAME, description="results go to <results>/<name>/")
    record: str | None = Field(
        default=None, min_length=1, description="the committed results folder, relative to the study file"
    )
    description: str = Field(default="", description="shown at the top of the report")
    factory_report: bool = Field(default=False, description="also factory_report.md and the trained tops")
    trials: list[TrialGroup] = Field(min_length=1, description="configs x variants x seeds")

    @field_validator("trials")
    @classmethod
    def _grid(cls, value: list[TrialGroup]) -> list[TrialGroup]:
        check_grid(sum(len(group.seeds) * len(group.variants) for group in value))
        return value


def _loc(loc: Sequence[Any]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def load_study(path: str | Path) -> StudyFile:
    """Read and validate a study file; every error is one ConfigError naming the key."""
    path = Path(path)
    data = load_yaml_file(path, "study")
    if not isinstance(data, dict):
        raise ConfigError(str(path), "a study file is a mapping with name and trials")
    try:
        return StudyFile.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        msg = (
            "unknown key"
            if first["type"] == "extra_forbidden"
            else first["msg"].removeprefix("Value error, ")
        )
        if first["type"].endswith("_type") and "input" in first:
            msg = f"{msg}, got {first['input']!r}"
        raise ConfigError(f"{path}: {_loc(first['loc'])}", msg) from None
