"""YAML file -> RunConfig, with errors that name the YAML path of the culprit."""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from rein2_tiers.config.schema import RunConfig
from rein2_tiers.errors import ConfigError

# PyYAML follows YAML 1.1, whose float pattern needs a dot: ``1e-3`` stays a string.
_YAML11_FLOAT_STRING = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


def format_path(loc: tuple[Any, ...]) -> str:
    """('hierarchy', 'nodes', 1, 'id') -> 'hierarchy.nodes[1].id'."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _reject_float_strings(data: Any, loc: tuple[Any, ...] = ()) -> None:
    if isinstance(data, str) and _YAML11_FLOAT_STRING.match(data):
        mantissa, _, exponent = data.lower().partition("e")
        fixed = (mantissa if "." in mantissa else mantissa + ".0") + "e" + exponent
        raise ConfigError(
            format_path(loc),
            f"got the string {data!r}: PyYAML reads {data} as a string, write {fixed} for a number",
        )
    if isinstance(data, Mapping):
        for key, value in data.items():
            _reject_float_strings(value, (*loc, key))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            _reject_float_strings(value, (*loc, i))


def parse_config(data: Mapping[str, Any]) -> RunConfig:
    """Validate a plain mapping (e.g. parsed YAML) into a RunConfig."""
    if not isinstance(data, Mapping):
        raise ConfigError("", f"the config must be a mapping, got {type(data).__name__}")
    _reject_float_strings(data)
    try:
        return RunConfig.model_validate(dict(data))
    except ValidationError as err:
        first = err.errors()[0]
        msg = first["msg"]
        if first["type"] == "extra_forbidden":
            msg = "unknown key"
        elif "input" in first and first["type"].endswith("_type"):
            msg = f"{msg}, got {first['input']!r}"
        raise ConfigError(format_path(tuple(first["loc"])), msg) from None


def load_config(path: str | Path) -> RunConfig:
    """Read and validate a YAML config file (schema only; see ``hierarchy.build_graph``)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ConfigError("", f"cannot read config {str(path)!r}: {err.strerror}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(err, "problem", None) or str(err)
        raise ConfigError("", f"{path}{where}: broken YAML: {problem}") from None
    return parse_config(data if data is not None else {})
