"""The repository speaks of the software only: no people, roles, issue numbers or work accounts.

Every tracked text file is searched (``git ls-files``) for words that describe how work was
organised rather than what the software does. A word with a meaning of its own in the software
(a pytest or Ray "session", ``session_seconds``, the paired race's ``lead``) passes through a narrow
allow-list: a regular expression the line must match, or the one file it belongs to.
"""

from __future__ import annotations

import re
import subprocess

import pytest
from conftest import ROOT

PATTERNS: dict[str, re.Pattern[str]] = {
    "engineer": re.compile(r"\bengineers?\b", re.I),
    "the lead": re.compile(r"\bthe lead\b", re.I),
    "issue number": re.compile(r"\bissues?[ -]#?\d+", re.I),
    "issue item": re.compile(r"\bitems? \d+[a-z]?\b(?! of)", re.I),
    "target label": re.compile(r"\btarget \d+[a-z]\b", re.I),
    "person label": re.compile(r"\b[CH]\d\b"),
    "session": re.compile(r"\bsessions?\b", re.I),
    "stop number": re.compile(r"\bstop \d+\b", re.I),
    "round": re.compile(r"\b(?:first|second|third|next|last) round\b", re.I),
    "work account": re.compile(r"\bwe did\b|\bsprint\b|\bticket\b|\breviewers?\b|\bmaintainers?\b", re.I),
}

# pattern -> what a line may say with it (the software's own meaning)
ALLOWED_LINES: dict[str, re.Pattern[str]] = {
    "session": re.compile(
        r"session_seconds|session_tmp|session_log|pytest|Ray'?s? session|session folder|own session"
        r"|whole session|the session ends|session's temporary",
        re.I,
    ),
}
# pattern -> the files where the word is the software's (the ``lead`` contestant of the study
# function ``transfer-paired``, rein2_tiers/experiments/paired.py)
ALLOWED_FILES: dict[str, re.Pattern[str]] = {
    "session": re.compile(r"^tests/conftest\.py$"),  # pytest's session hook
}
PROSE = re.compile(r"^(docs/|README\.md$)")  # the documentation, checked on its own
SELF = "tests/test_wording.py"  # holds the patterns and their examples


def _tracked() -> list[str]:
    run = subprocess.run(["git", "-C", str(ROOT), "ls-files"], capture_output=True, text=True, check=True)
    return [p for p in run.stdout.splitlines() if (ROOT / p).is_file()]


def _hits(paths: list[str]) -> list[str]:
    found = []
    for path in paths:
        try:
            text = (ROOT / path).read_text()
        except (UnicodeDecodeError, OSError):
            continue  # a binary file
        for n, line in enumerate(text.splitlines(), 1):
            for name, pattern in PATTERNS.items():
                if not pattern.search(line):
                    continue
                if name in ALLOWED_FILES and ALLOWED_FILES[name].search(path):
                    continue
                if name in ALLOWED_LINES and not pattern.search(ALLOWED_LINES[name].sub("", line)):
                    continue
                found.append(f"{path}:{n}: {name}: {line.strip()[:120]}")
    return found


def test_the_patterns_catch_what_they_are_for() -> None:
    """Each pattern finds its word, and the allow-lists let only the software's meaning through."""
    lines = {
        "engineer": "engineer C1's baselines",
        "the lead": "run by the lead after it",
        "issue number": "one experiment of issue 22 (and Issue-9)",
        "issue item": "Issue 22 item 5b, the tuning tops",
        "target label": "the dotted line is target 5a's budget",
        "person label": "H2 ran the seeds",
        "session": "stopped after 5 s in this session",
        "stop number": "at stop 3 the run was resumed",
        "round": "a cheaper adaptation (second round)",
        "work account": "we did it twice",
    }
    assert set(lines) == set(PATTERNS)
    for name, line in lines.items():
        assert PATTERNS[name].search(line), name
    assert not PATTERNS["session"].search(ALLOWED_LINES["session"].sub("", '"session_seconds": 3'))
    assert PATTERNS["session"].search(ALLOWED_LINES["session"].sub("", "this session's machine"))
    assert not PATTERNS["issue item"].search("the first item of a list")
    assert not PATTERNS["person label"].search("a C10 cell, table H12, #c3e6cb")


def test_the_code_and_its_records_speak_of_the_software_only() -> None:
    hits = _hits([p for p in _tracked() if not PROSE.search(p) and p != SELF])
    assert not hits, "\n".join(hits)


@pytest.mark.parametrize("part", ["README.md", "docs"])
def test_the_docs_speak_of_the_software_only(part: str) -> None:
    hits = _hits([p for p in _tracked() if PROSE.search(p) and p.startswith(part)])
    assert not hits, "\n".join(hits)
