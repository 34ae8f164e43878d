"""The shell commands that README.md and docs/ show, as argv lists, for tests/test_shown_commands.py.

A fenced block in ``bash``, ``sh``, ``shell`` or ``console`` is read as a shell would read it, to
the extent the docs use the shell: ``#`` comments, ``\\`` continuations, quotes over several
lines, ``&&`` / ``||`` / ``;`` / ``|`` between commands, ``NAME=value`` assignments (a later
``$NAME`` or ``${NAME}`` is replaced by the value, command by command) and ``NAME=value command``
environment prefixes (dropped). A ``$ `` prompt is cut.
"""

from __future__ import annotations

import re
import shlex
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHELL_LANGS = {"bash", "sh", "shell", "console"}
SEPARATORS = {"&&", "||", ";", "|"}
_FENCE = re.compile(r"^(\s*)```(\w*)\s*$")
_ASSIGN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*=")


@dataclass(frozen=True)
class DocCommand:
    """One command of a doc: where it is (``README.md:21``) and its words."""

    where: str
    argv: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.where}: {shlex.join(self.argv)}"


def doc_files() -> list[Path]:
    """README.md and every page under docs/."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def shell_blocks(path: Path) -> Iterator[tuple[int, list[str]]]:
    """(line of the first command line, lines) of each fenced shell block of ``path``."""
    lines = path.read_text().splitlines()
    i = 0
    while i < len(lines):
        match = _FENCE.match(lines[i])
        if not match:
            i += 1
            continue
        end = next((j for j in range(i + 1, len(lines)) if lines[j].strip() == "```"), len(lines))
        if match[2] in SHELL_LANGS:
            yield i + 2, [line.strip() for line in lines[i + 1 : end]]
        i = end + 1


def _closed(text: str) -> bool:
    try:
        shlex.split(text, comments=True)
    except ValueError:  # an open quote: the command goes on on the next line
        return False
    return True


def _logical_lines(first: int, lines: list[str]) -> Iterator[tuple[int, str]]:
    """Lines with their ``\\`` continuations and quoted newlines joined, numbered by their first line."""
    text, start = "", first
    for number, line in enumerate(lines, first):
        if not text:
            start, line = number, line.removeprefix("$ ")
        if line.endswith("\\"):
            text += line[:-1] + " "
        elif not _closed(text + line):
            text += line + "\n"
        else:
            yield start, text + line
            text = ""
    if text:
        yield start, text


def _expand(text: str, variables: dict[str, str]) -> str:
    return re.sub(r"\$\{?([A-Za-z_][A-Za-z0-9_]*)\}?", lambda m: variables.get(m[1], m[0]), text)


def _word(raw: str, variables: dict[str, str]) -> str:
    """A raw token (quotes kept) as the shell passes it on: variables expanded, quotes removed."""
    if not raw.startswith("'"):
        raw = _expand(raw, variables)
    return "".join(shlex.split(raw)) if raw.strip("'\"") else ""


def commands(path: Path, root: Path = ROOT) -> Iterator[DocCommand]:
    """Every command of every shell block of ``path``, in order, placed by its path below ``root``."""
    name = path.relative_to(root)
    for first, lines in shell_blocks(path):
        variables: dict[str, str] = {}
        for number, line in _logical_lines(first, lines):
            lexer = shlex.shlex(line, posix=False, punctuation_chars=";&|")
            lexer.whitespace_split, lexer.commenters = True, "#"
            raw: list[str] = []
            for token in [*lexer, ";"]:
                if token not in SEPARATORS:
                    raw.append(token)
                    continue
                words = [_word(token, variables) for token in raw]  # as the shell: per command
                while words and _ASSIGN.match(words[0]):
                    key, value = words.pop(0).split("=", 1)
                    if not words:
                        variables[key] = value
                if words:
                    yield DocCommand(f"{name}:{number}", tuple(words))
                raw = []


def all_commands() -> list[DocCommand]:
    """:func:`commands` of every :func:`doc_files` page."""
    return [command for path in doc_files() for command in commands(path)]
