"""YAML file -> RunConfig, with errors that name the YAML path of the culprit."""

from __future__ import annotations

import json
import os
import re
import stat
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
        msg = first["msg"].removeprefix("Value error, ")
        if first["type"] == "extra_forbidden":
            msg = "unknown key"
        elif "input" in first and first["type"].endswith("_type"):
            msg = f"{msg}, got {first['input']!r}"
        raise ConfigError(format_path(tuple(first["loc"])), msg) from None


MAX_ALIASES = 100
"""YAML aliases (``*name``) allowed in one config; real configs need a handful."""
MAX_NODES = 100_000
"""YAML nodes in a config once aliases are expanded: an alias bomb stops here, not in memory."""
MAX_DEPTH = 100
"""Nesting depth of a config."""


class _Loader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses duplicate keys, naming both lines."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue  # ``<<: *base`` keys may be overridden; that is what merging is for
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            try:
                if key in seen:
                    raise _DuplicateKey(key, seen[key], line)
                seen[key] = line
            except TypeError:  # an unhashable key; SafeLoader reports it below
                continue
        return super().construct_mapping(node, deep=deep)


class _DuplicateKey(Exception):
    def __init__(self, key: Any, first: int, second: int) -> None:
        self.key, self.first, self.second = key, first, second


def _check_size(root: yaml.Node) -> None:
    """Refuse alias bombs: too many aliases, or too many nodes once aliases are expanded."""
    sizes: dict[int, int] = {}
    aliases = 0

    def size(node: yaml.Node, depth: int) -> int:
        if depth > MAX_DEPTH:
            raise ConfigError("", f"nested deeper than {MAX_DEPTH} levels (line {node.start_mark.line + 1})")
        if id(node) in sizes:
            return sizes[id(node)]
        total = 1
        if isinstance(node, yaml.SequenceNode):
            total += sum(size(child, depth + 1) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            total += sum(size(k, depth + 1) + size(v, depth + 1) for k, v in node.value)
        sizes[id(node)] = total
        return total

    def count_shared(node: yaml.Node, seen: set[int]) -> None:
        nonlocal aliases
        stack = [node]
        while stack:
            current = stack.pop()
            if id(current) in seen:
                aliases += 1
                continue
            seen.add(id(current))
            if isinstance(current, yaml.SequenceNode):
                stack.extend(current.value)
            elif isinstance(current, yaml.MappingNode):
                stack.extend(item for pair in current.value for item in pair)

    count_shared(root, set())
    if aliases > MAX_ALIASES:
        raise ConfigError("", f"{aliases} YAML aliases; at most {MAX_ALIASES} are allowed in a config")
    total = size(root, 0)
    if total > MAX_NODES:
        raise ConfigError("", f"expands to {total:,} YAML nodes (aliases expanded); at most {MAX_NODES:,}")


MAX_CONFIG_BYTES = 1_000_000
"""Largest config file read (real configs are a few kB)."""


def read_limited(path: Path, limit: int, what: str = "config") -> bytes:
    """A regular file's bytes, at most ``limit`` of them: a FIFO, a device or a huge file is refused.

    Opened non-blocking (a FIFO without a writer would block ``open``), then checked with ``fstat``.
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as err:
        raise ConfigError("", f"cannot read {what} {str(path)!r}: {err.strerror}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = "it is a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
            raise ConfigError("", f"cannot read {what} {str(path)!r}: {kind}")
        os.set_blocking(fd, True)
        chunks, size = [], 0
        while size <= limit and (chunk := os.read(fd, min(1 << 20, limit + 1 - size))):
            chunks.append(chunk)
            size += len(chunk)
        raw = b"".join(chunks)
    except OSError as err:
        raise ConfigError("", f"cannot read {what} {str(path)!r}: {err.strerror}") from None
    finally:
        os.close(fd)
    if len(raw) > limit:
        raise ConfigError("", f"{what} {str(path)!r} is larger than {limit:,} bytes")
    return raw


def _read_text(path: Path, what: str = "config") -> str:
    raw = read_limited(path, MAX_CONFIG_BYTES, what)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        line = raw[: err.start].count(b"\n") + 1
        raise ConfigError(
            "", f"{path} line {line}: not UTF-8 text (byte 0x{raw[err.start]:02x} at offset {err.start})"
        ) from None


def load_yaml(text: str, source: str = "<string>") -> Any:
    """Parse YAML safely: no duplicate keys, bounded aliases and depth; errors are ConfigError."""
    try:
        loader = _Loader(text)  # the reader checks every character here (an ESC, DEL or NUL byte)
    except yaml.reader.ReaderError as err:
        line = text[: err.position].count("\n") + 1
        raise ConfigError(
            "", f"{source} line {line}: control character 0x{err.character:02x} is not allowed in YAML"
        ) from None
    try:
        root = loader.get_single_node()
        if root is None:
            return None
        try:
            _check_size(root)
        except ConfigError as err:
            raise ConfigError("", f"{source}: {err.message}") from None
        return loader.construct_document(root)
    except _DuplicateKey as dup:
        raise ConfigError(
            "", f"{source} line {dup.second}: duplicate key {dup.key!r} (first at line {dup.first})"
        ) from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(err, "problem", None) or str(err)
        raise ConfigError("", f"{source}{where}: broken YAML: {problem}") from None
    except RecursionError:
        raise ConfigError("", f"{source}: nested too deeply to read") from None
    finally:
        loader.dispose()


def load_config(path: str | Path) -> RunConfig:
    """Read and validate a YAML config file (schema only; see ``hierarchy.build_graph``)."""
    path = Path(path)
    data = load_yaml(_read_text(path), str(path))
    return parse_config(data if data is not None else {})


def load_yaml_file(path: str | Path, what: str = "file") -> Any:
    """Any user YAML file (a study, a transfer spec) read like a config: bounded size, aliases, depth."""
    path = Path(path)
    return load_yaml(_read_text(path, what), str(path))


def load_json_file(path: str | Path, what: str = "file", limit: int = MAX_CONFIG_BYTES) -> Any:
    """A JSON file the user may have edited: bounded size, a regular file, any parse failure a ConfigError."""
    path = Path(path)
    raw = read_limited(path, limit, what)
    try:
        return json.loads(raw)
    except (ValueError, UnicodeDecodeError) as err:
        raise ConfigError("", f"{what} {str(path)!r} is not JSON: {err}") from None
    except RecursionError:
        raise ConfigError("", f"{what} {str(path)!r} is nested too deeply to read") from None
