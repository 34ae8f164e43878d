"""The transfer kind of study file: one experiment of issue 22, one trial per script call, resumable.

The transfer experiments (the conditioned tops, the race on new tasks, the adaptation, the
baselines) are scripts in ``benchmarks/`` that write one JSON per finished unit and skip finished
ones. The package never imports them (the baselines need ``benchmarks/race.py``'s referee and the
``[bench]`` extra); a transfer study names the script, the axes of its trials and the files each
trial writes, and runs one trial as one call of the script, in its own process::

    kind: transfer
    name: transfer_heldout_baselines
    results: transfer_heldout/baselines      # below the results parent (benchmarks/results)
    command: [benchmarks/transfer_baselines.py, --member, "{member}", --algos, "{algo}",
              --seeds, "{seed}", --budget, "20000", --out, "{results}"]
    axes: {member: [mirror, long-heavy-pole], algo: [ars, ppo], seed: [10, 11]}
    outputs: ["{member}/{algo}_seed{seed}.json"]
    expect: {budget: 20000}                   # a result of another setting reads "changed"
    fields: {own: confirmed_env_steps}        # report columns: header -> dotted key of outputs[0]

``{name}`` in ``command`` / ``outputs`` is an axis value, a variant's value or ``{results}`` (the
results folder); a command item that is exactly ``{key}`` of a list-valued variant entry is
replaced by that list (optional flags). ``variants`` (default one, ``base``) maps a name to such
entries. A trial is finished when every output exists and each JSON one holds ``expect``: committed results
count as finished, so rerunning the study retrains nothing that is committed.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, field_validator, model_validator

from rein2_tiers.config.load import load_yaml_file
from rein2_tiers.errors import ConfigError
from rein2_tiers.study.format import read_json
from rein2_tiers.study.schema import NAME, _loc, _Strict, check_grid
from rein2_tiers.study.trials import is_locked

Value = int | float | str
_PLACEHOLDER = re.compile(r"\{(\w+)\}")


class TransferStudy(_Strict):
    """A transfer study file (``kind: transfer``)."""

    kind: Literal["transfer"]
    name: str = Field(pattern=NAME, description="the study's name (trial ids, the report's title)")
    description: str = Field(default="", description="shown at the top of the report")
    results: str = Field(min_length=1, description="results folder, below the results parent")
    command: list[str] = Field(min_length=1, description="script (relative to the checkout) and its args")
    axes: dict[str, list[Value]] = Field(min_length=1, description="name -> values; trials = product")
    variants: dict[str, dict[str, str | list[str]]] = Field(
        default_factory=lambda: {"base": dict[str, str | list[str]]()},
        description="name -> {placeholder: string, or list spliced as arguments}",
    )
    outputs: list[str] = Field(min_length=1, description="files one trial writes, below results")
    expect: dict[str, Any] = Field(default_factory=dict, description="dotted key -> value in every output")
    fields: dict[str, str] = Field(default_factory=dict, description="report header -> dotted key")
    report_command: list[str] | None = Field(default=None, description="a script writing the tables")

    @field_validator("command")
    @classmethod
    def _script(cls, value: list[str]) -> list[str]:
        if not value[0].endswith(".py"):
            raise ValueError(f"the first item is the script to run (a .py file), got {value[0]!r}")
        return value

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


CHECKOUT = Path(__file__).resolve().parents[2]
"""The checkout this package runs from: a transfer study's scripts are its ``benchmarks/`` ones only."""


def checked_script(item: str, where: str) -> Path:
    """The script a study names, as a path inside this checkout's ``benchmarks/`` (symlinks resolved).

    A study file is data: an absolute path, a ``..`` escape or a link out of ``benchmarks/`` would
    let it run any program, so each is refused before anything runs or is written.
    """
    parts = Path(item).parts
    if Path(item).is_absolute() or ".." in parts or not parts or parts[0] != "benchmarks":
        raise ConfigError(where, f"{item!r} is not a script of the package's benchmarks/ folder")
    script = (CHECKOUT / item).resolve()
    if not script.is_relative_to((CHECKOUT / "benchmarks").resolve()):
        raise ConfigError(where, f"{item!r} links to {str(script)!r}, outside the package's benchmarks/")
    if not script.is_file():
        raise ConfigError(where, f"{item!r}: no such script in {CHECKOUT / 'benchmarks'}")
    return script


@dataclass(frozen=True)
class ScriptTrial:
    """One call of the study's script: its id, argv (after the interpreter) and output files."""

    id: str
    argv: tuple[str, ...]
    outputs: tuple[Path, ...]
    values: dict[str, Value]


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


def build_script_trials(study: TransferStudy, out: Path, shown: str) -> list[ScriptTrial]:
    """Every variant x axes combination; ``shown`` is ``{results}`` as the script is given it."""
    trials = []
    names = list(study.axes)
    for variant, entries in study.variants.items():
        for combo in itertools.product(*study.axes.values()):
            values: dict[str, Any] = {**dict(zip(names, combo, strict=True)), **entries}
            values.update(variant=variant, results=shown)
            argv: list[str] = []
            for item in study.command:
                key = item[1:-1]
                if item == f"{{{key}}}" and isinstance(values.get(key), list):
                    argv += [str(v) for v in values[key]]
                else:
                    argv.append(_fill(item, values, "command"))
            parts = [f"s{v}" if n == "seed" else str(v) for n, v in zip(names, combo, strict=True)]
            tid = "-".join([variant, *parts]) if len(study.variants) > 1 else "-".join(parts)
            outputs = tuple(out / _fill(o, values, "outputs") for o in study.outputs)
            trials.append(ScriptTrial(tid, tuple(argv), outputs, dict(zip(names, combo, strict=True))))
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


def script_trial_status(study: TransferStudy, trial: ScriptTrial, out: Path) -> str:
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
