"""Parse the arguments of shown commands exactly as their programs do, and stop there.

    python tests/parse_only.py jobs.json

``jobs.json``: a list of ``{"script": path}`` or ``{"module": name}`` jobs, each with ``"argv"``.
Each job imports its script (by path) or module and calls its ``main()`` with ``sys.argv`` set as
``python X.py`` and ``python -m`` would, with ``argparse.ArgumentParser.parse_args`` replaced: the
real parse, then a stop, so nothing after it runs. One interpreter reads every job, so torch and
SB3 are imported once. Prints a JSON list, one ``{"parsed": bool, "error": str, "empty": [flags]}``
per job: ``parsed`` false with argparse's message when the arguments are refused (or the program
ended before it parsed any); ``empty``, the ``nargs="*"`` options the command gives bare, so that
they parse to ``[]`` (a bare ``--baselines`` means "none", not "all").
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.util
import inspect
import io
import json
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

_parse_args = argparse.ArgumentParser.parse_args


class Parsed(Exception):
    """Raised in place of the program's continuing: its namespace and its parsers."""

    def __init__(self, namespace: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
        self.namespace, self.parser = namespace, parser


def _stop_after_parse(self: argparse.ArgumentParser, *args: Any, **kwargs: Any) -> argparse.Namespace:
    raise Parsed(_parse_args(self, *args, **kwargs), self)


def _parsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    """``parser`` and every subparser below it."""
    out = [parser]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in dict.fromkeys(action.choices.values()):
                out += _parsers(sub)
    return out


def _bare_empty(parsed: Parsed, argv: list[str]) -> list[str]:
    """The ``nargs="*"`` options given with no value in ``argv`` that parsed to an empty list."""
    out = []
    for parser in _parsers(parsed.parser):
        for action in parser._actions:
            if action.nargs != "*" or not action.option_strings:
                continue
            empty = getattr(parsed.namespace, action.dest, None) == []
            for i, word in enumerate(argv):
                bare = i + 1 == len(argv) or argv[i + 1].startswith("-")
                if word in action.option_strings and bare and empty:
                    out.append(word)
    return sorted(set(out))


def _load(job: dict[str, Any]) -> ModuleType:
    """The job's script (imported by path, under a name of its own) or module."""
    if "module" in job:
        return importlib.import_module(job["module"])
    path = Path(job["script"]).resolve()
    spec = importlib.util.spec_from_file_location(f"shown_{path.stem}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run(job: dict[str, Any]) -> dict[str, Any]:
    """Run one job up to its parse; see the module docstring."""
    argv = list(job["argv"])
    target = job.get("script") or job["module"]
    saved_argv = sys.argv[:]
    sys.argv = [target, *argv]
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            entry = _load(job).main
            code = entry(argv) if inspect.signature(entry).parameters else entry()
        if code:  # a main() that turns its SystemExit into a return code
            raise SystemExit(code)
    except Parsed as parsed:
        return {"parsed": True, "error": "", "empty": _bare_empty(parsed, argv)}
    except SystemExit as stop:
        message = err.getvalue().strip().splitlines()
        return {"parsed": False, "error": message[-1] if message else f"exit {stop.code}", "empty": []}
    except Exception as exc:
        return {"parsed": False, "error": f"{type(exc).__name__}: {exc}", "empty": []}
    finally:
        sys.argv = saved_argv
    return {"parsed": False, "error": "ended without parsing arguments", "empty": []}


def main() -> None:
    argparse.ArgumentParser.parse_args = _stop_after_parse  # type: ignore[method-assign]
    with open(sys.argv[1]) as f:
        jobs = json.load(f)
    print(json.dumps([run(job) for job in jobs]))


if __name__ == "__main__":
    main()
