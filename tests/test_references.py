"""Every page, script and tool a tracked file points to exists in the checkout.

Config comments, study descriptions, committed reports and docstrings name pages of the docs
(``docs/guide/studies.md``) and, in configs and study files, the scripts that rerun something
(``benchmarks/mountaincar_ceiling.py``). When a page moves or a script is replaced by a command,
these names are what goes stale. A mention that says the script is gone ("the former
``python benchmarks/race.py``", "formerly ...") is history and is allowed.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
import yaml
from conftest import ROOT

TEXT_SUFFIXES = (".md", ".yaml", ".yml", ".py", ".txt")
DOC_PAGE = re.compile(r"(?<![\w/.-])docs/[\w./-]*?\.md\b")
SCRIPT = re.compile(r"(?<![\w/.-])(?:benchmarks|scripts)/[\w./-]*?\.py\b")
HISTORY = re.compile(r"\bformer(?:ly)?\b", re.IGNORECASE)


def _tracked() -> list[Path]:
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    here = Path(__file__).resolve()  # its examples name missing pages on purpose
    paths = [ROOT / name for name in out.split("\0") if name.endswith(TEXT_SUFFIXES)]
    return [path for path in paths if path.resolve() != here]


def _text(path: Path) -> str | None:
    """The file's text, or None for a binary, an unreadable or a deleted (not yet committed) file."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if b"\0" in data:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def _where(root: Path, path: Path, text: str, start: int) -> str:
    return f"{path.relative_to(root)}:{text.count(chr(10), 0, start) + 1}"


def missing_doc_pages(root: Path, paths: list[Path]) -> list[str]:
    """``file:line: docs/....md`` for each named docs page that is not in the checkout."""
    bad = []
    for path in paths:
        text = _text(path)
        if text is None:
            continue
        for m in DOC_PAGE.finditer(text):
            if not (root / m.group()).is_file():
                bad.append(f"{_where(root, path, text, m.start())}: {m.group()}")
    return bad


def _comments_and_description(text: str) -> str:
    """What a YAML file says in prose: its comments, and its ``description`` if it has one."""
    parts = [line.split("#", 1)[1] for line in text.splitlines() if "#" in line]
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        data = None
    if isinstance(data, dict) and isinstance(data.get("description"), str):
        parts.append(data["description"])
    return "\n".join(parts)


def _is_prose_with_scripts(root: Path, path: Path) -> bool:
    rel = path.relative_to(root).as_posix()
    if rel.endswith((".yaml", ".yml")):
        return rel.startswith(("configs/", "benchmarks/"))
    return rel.startswith("benchmarks/results/") and rel.endswith("/study.md")


def missing_scripts(root: Path, paths: list[Path]) -> list[str]:
    """``file: path.py`` for each script a config comment or study description names that is gone,
    unless the same line calls it former."""
    bad = []
    for path in paths:
        if not _is_prose_with_scripts(root, path):
            continue
        text = _text(path)
        if text is None:
            continue
        prose = _comments_and_description(text) if path.suffix in (".yaml", ".yml") else text
        for line in prose.splitlines():
            for m in SCRIPT.finditer(line):
                if not (root / m.group()).is_file() and not HISTORY.search(line[: m.start()]):
                    bad.append(f"{path.relative_to(root)}: {m.group()}")
    return bad


def test_every_named_docs_page_exists() -> None:
    bad = missing_doc_pages(ROOT, _tracked())
    assert not bad, "pages that do not exist:\n" + "\n".join(bad)


def test_every_script_a_config_or_study_names_exists() -> None:
    bad = missing_scripts(ROOT, _tracked())
    assert not bad, "scripts that do not exist (name what replaced them):\n" + "\n".join(bad)


def test_the_checks_catch_a_moved_page_and_a_removed_script(tmp_path: Path) -> None:
    (tmp_path / "docs" / "guide").mkdir(parents=True)
    (tmp_path / "docs" / "guide" / "studies.md").write_text("# Studies\n")
    (tmp_path / "configs").mkdir()
    config = tmp_path / "configs" / "a.yaml"
    config.write_text(
        "# see docs/no_such_page.md and docs/guide/studies.md\n"
        "# rerun: python benchmarks/no_such_script.py; formerly benchmarks/gone_too.py\n"
        "description: made by scripts/not_there.py\n"
    )
    assert missing_doc_pages(tmp_path, [config]) == ["configs/a.yaml:1: docs/no_such_page.md"]
    assert missing_scripts(tmp_path, [config]) == [
        "configs/a.yaml: benchmarks/no_such_script.py",
        "configs/a.yaml: scripts/not_there.py",
    ]
