"""The transfer kind of study file: one call of a registered package function per trial, resumable.

The transfer experiments (the conditioned tops, the race on new tasks, the adaptation, the
baselines' race) are functions of the package, registered by name (``registry`` kind
``study_function``); each writes one JSON per finished unit and skips finished ones. A transfer
study names the function, its arguments (checked by the function's pydantic model before anything
runs), the axes of its trials and the files each trial writes::

    kind: transfer
    name: transfer_heldout_baselines
    results: transfer_heldout/baselines      # below the results parent (./rein2_results, or --results)
    run: race
    args: {env: "{member}", contestants: ["{algo}"], seeds: ["{seed}"], budget: 20000,
           every: 500, out: "{results}"}
    axes: {member: [mirror, long-heavy-pole], algo: [ars, ppo], seed: [10, 11]}
    outputs: ["{member}/{algo}_seed{seed}.json"]
    expect: {budget: 20000}                   # a result of another setting reads "changed"
    fields: {own: confirmed_env_steps}        # report columns: header -> dotted key of outputs[0]

``{name}`` in ``args`` / ``outputs`` is an axis value, a variant's value or ``{results}`` (the
results folder); an ``args`` string that is exactly ``{key}`` becomes the value itself (a number,
a list, null), and inside a list a list value is spliced in. ``variants`` (default one, ``base``)
maps a name to such values. Relative paths in ``args`` are the study's checkout's. A trial is
finished when every output exists and each JSON one holds ``expect``: committed results count as
finished, so rerunning the study retrains nothing that is committed. ``report: {run, args}`` calls
one more registered function after the trials (the experiment's own tables).
"""

from __future__ import annotations

import inspect
import itertools
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, get_type_hints

from pydantic import BaseModel, Field, ValidationError, field_validator, model_validator

from rein2_tiers import registry
from rein2_tiers.config.load import load_yaml_file
from rein2_tiers.errors import ConfigError, UnknownNameError
from rein2_tiers.study.format import read_json
from rein2_tiers.study.schema import NAME, _loc, _Strict, check_grid
from rein2_tiers.study.trials import is_locked

Value = int | float | str
_PLACEHOLDER = re.compile(r"\{(\w+)\}")


class Call(_Strict):
    """A registered function and its arguments (placeholders filled per trial)."""

    run: str = Field(description="a registered study function (registry kind study_function)")
    args: dict[str, Any] = Field(default_factory=dict, description="its arguments, validated by its model")

    @field_validator("run")
    @classmethod
    def _registered(cls, value: str) -> str:
        if not registry.is_registered("study_function", value):
            raise ValueError(
                f"{value!r} is no study function; known: {', '.join(registry.names('study_function'))}"
            )
        return value


class TransferStudy(Call):
    """A transfer study file (``kind: transfer``)."""

    kind: Literal["transfer"]
    name: str = Field(pattern=NAME, description="the study's name (trial ids, the report's title)")
    description: str = Field(default="", description="shown at the top of the report")
    results: str = Field(min_length=1, description="results folder, below the results parent")
    axes: dict[str, list[Value]] = Field(min_length=1, description="name -> values; trials = product")
    variants: dict[str, dict[str, Any]] = Field(
        default_factory=lambda: {"base": dict[str, Any]()},
        description="name -> {placeholder: value}",
    )
    outputs: list[str] = Field(min_length=1, description="files one trial writes, below results")
    expect: dict[str, Any] = Field(default_factory=dict, description="dotted key -> value in every output")
    fields: dict[str, str] = Field(default_factory=dict, description="report header -> dotted key")
    report: Call | None = Field(default=None, description="a function writing the experiment's tables")

    @model_validator(mode="after")
    def _grid(self) -> TransferStudy:
        check_grid(len(self.variants) * math.prod(len(values) for values in self.axes.values()))
        return self

    @field_validator("axes", "variants")
    @classmethod
    def _names(cls, value: dict[str, Any]) -> dict[str, Any]:
        for name, values in value.items():
            if not re.match(NAME, name) or (not values and isinstance(values, list)):
                raise ValueError(f"{name!r}: a name of letters, digits, '_', '.', '+' with values")
        return value


def study_function(name: str) -> tuple[Callable[[Any], object], type[BaseModel]]:
    """The registered function and the pydantic model of its one argument."""
    fn = registry.resolve("study_function", name)
    first = next(iter(inspect.signature(fn).parameters))
    model = get_type_hints(fn).get(first)
    if not (isinstance(model, type) and issubclass(model, BaseModel)):
        raise UnknownNameError(f"study function {name!r} takes no pydantic model as its first argument")
    return fn, model


def checked_args(call: Call, values: dict[str, Any], root: Path, where: str) -> BaseModel:
    """``call.args`` filled with ``values``, checked by the function's model; relative paths: ``root``'s."""
    _, model = study_function(call.run)
    filled = {k: fill_value(v, values, f"{where}.{k}") for k, v in call.args.items()}
    try:
        args = model.model_validate(filled)
    except ValidationError as err:
        first = err.errors()[0]
        raise ConfigError(f"{where}.{_loc(first['loc'])}", first["msg"]) from None
    rooted = _rooted(args, root)
    assert isinstance(rooted, BaseModel)
    return rooted


def _rooted(value: Any, root: Path) -> Any:
    """``value`` with every relative path in it (in lists and nested models too) made ``root``'s."""
    if isinstance(value, Path):
        return value if value.is_absolute() else root / value
    if isinstance(value, list):
        return [_rooted(v, root) for v in value]
    if isinstance(value, BaseModel):
        update = {k: _rooted(v, root) for k, v in value}
        changed = {k: v for k, v in update.items() if v is not getattr(value, k)}
        return value.model_copy(update=changed) if changed else value
    return value


@dataclass(frozen=True)
class FunctionTrial:
    """One call of the study's function: its id, its checked arguments and its output files."""

    id: str
    args: BaseModel
    outputs: tuple[Path, ...]
    values: dict[str, Value]

    def shown(self) -> str:
        """The arguments as one line (``status``)."""
        return " ".join(f"{k}={v}" for k, v in self.args.model_dump(exclude_defaults=True).items())


def is_transfer(path: str | Path) -> bool:
    """Whether a study file is of the transfer kind (``kind: transfer``)."""
    try:
        data = load_yaml_file(path, "study")
    except ConfigError:
        return False  # load_study says what is wrong with it
    return isinstance(data, dict) and data.get("kind") == "transfer"


def load_transfer_study(path: str | Path) -> TransferStudy:
    """Read and validate a transfer study; every error is one ConfigError naming the key."""
    data = load_yaml_file(path, "study")
    try:
        return TransferStudy.model_validate(data)
    except ValidationError as err:
        first = sorted(err.errors(), key=lambda e: e["type"] != "extra_forbidden")[0]  # a typo first
        msg = (
            "unknown key"
            if first["type"] == "extra_forbidden"
            else first["msg"].removeprefix("Value error, ")
        )
        raise ConfigError(f"{path}: {_loc(first['loc']) or 'axes'}", msg) from None


def _fill(text: str, values: dict[str, Any], where: str) -> str:
    def one(m: re.Match[str]) -> str:
        if m.group(1) not in values or isinstance(values[m.group(1)], list):
            raise ConfigError(where, f"{m.group(0)} is not an axis, a variant's string or {{results}}")
        return str(values[m.group(1)])

    return _PLACEHOLDER.sub(one, text)


def fill_value(value: Any, values: dict[str, Any], where: str) -> Any:
    """Placeholders filled: an exact ``{key}`` string becomes the value; lists splice list values."""
    if isinstance(value, str):
        key = value[1:-1]
        if value == f"{{{key}}}" and key in values and not isinstance(values[key], str):
            return values[key]
        return _fill(value, values, where)
    if isinstance(value, list):
        out: list[Any] = []
        for item in value:
            filled = fill_value(item, values, where)
            spliced = isinstance(filled, list) and isinstance(item, str) and item.startswith("{")
            out += filled if spliced else [filled]
        return out
    if isinstance(value, dict):
        return {k: fill_value(v, values, f"{where}.{k}") for k, v in value.items()}
    return value


def build_function_trials(study: TransferStudy, out: Path, root: Path) -> list[FunctionTrial]:
    """Every variant x axes combination, its arguments checked (``{results}`` is ``out``)."""
    trials = []
    names = list(study.axes)
    for variant, entries in study.variants.items():
        for combo in itertools.product(*study.axes.values()):
            values: dict[str, Any] = {**dict(zip(names, combo, strict=True)), **entries}
            values.update(variant=variant, results=str(out))
            args = checked_args(study, values, root, "args")
            parts = [f"s{v}" if n == "seed" else str(v) for n, v in zip(names, combo, strict=True)]
            tid = "-".join([variant, *parts]) if len(study.variants) > 1 else "-".join(parts)
            outputs = tuple(out / _fill(o, values, "outputs") for o in study.outputs)
            trials.append(FunctionTrial(tid, args, outputs, dict(zip(names, combo, strict=True))))
    return trials


def dotted(data: Any, key: str) -> Any:
    """``data["a"][0]["b"]`` for ``"a.0.b"``; None where a part is missing."""
    for part in key.split("."):
        if isinstance(data, list) and part.isdigit() and int(part) < len(data):
            data = data[int(part)]
        elif isinstance(data, dict) and part in data:
            data = data[part]
        else:
            return None
    return data


def function_trial_status(study: TransferStudy, trial: FunctionTrial, out: Path) -> str:
    """finished | running (locked) | changed (an output of another setting) | partial | new."""
    present = [p for p in trial.outputs if p.is_file()]
    results = [p for p in present if p.suffix == ".json"]  # other outputs (a model zip) only exist
    held = all(dotted(read_json(p), k) == v for p in results for k, v in study.expect.items())
    if present and len(present) == len(trial.outputs) and held:
        return "finished"
    if is_locked(out / "runs" / trial.id):
        return "running"
    if present and not held:
        return "changed"
    return "partial" if present else "new"
