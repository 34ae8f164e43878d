"""Every command README.md and docs/ show is one that its program accepts as written at this commit.

The commands come from the docs' fenced shell blocks (tests/shown_commands.py), all of them: also
those too long to run in the suite (studies, benchmarks, installs). Each is checked the way its
program would take it, without running the work it starts:

* ``rein2 ...`` and ``python X.py ...`` / ``python -m MODULE ...`` parse their arguments with the
  program's own argparse (tests/parse_only.py: one interpreter, stopped right after the parse);
  a refused argument, a verb or option that no longer exists, or a ``nargs="*"`` option given
  bare (it parses to ``[]``: "none", whatever the text around it says) is a failure;
* the source files they name (``*.py``, ``*.yaml`` and ``*.yml`` paths, globs included) exist;
* ``pip install`` names extras that pyproject.toml declares, and ``python -m`` a module the test
  command installs.

Shell helpers around a command (``nice``, ``time``, ``env``, ``NAME=value``) are looked through;
commands of other programs (``ray start``, ``git``) are left to their programs.
"""

from __future__ import annotations

import glob
import importlib.util
import json
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from shown_commands import ROOT, DocCommand, all_commands, commands

PARSE_ONLY = Path(__file__).with_name("parse_only.py")
WRAPPERS = {"nice": {"-n"}, "time": set(), "env": set(), "nohup": set()}
SOURCE = re.compile(r"^[\w.*\-/]+\.(py|ya?ml)$")
PLACEHOLDER = re.compile(r"^\[?[A-Z][A-Z0-9_]*\.")
EXTRAS = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"])


def _unwrap(argv: tuple[str, ...]) -> tuple[str, ...]:
    """``argv`` without leading ``nice -n 10``, ``time``, ``env A=b`` and ``A=b`` words."""
    words = list(argv)
    while words:
        if words[0] in WRAPPERS:
            takes_value = WRAPPERS[words.pop(0)]
            while words and words[0].startswith("-"):
                words.pop(0) if words[0] not in takes_value else (words.pop(0), words.pop(0))
        elif re.match(r"^[A-Za-z_]\w*=", words[0]):
            words.pop(0)
        else:
            break
    return tuple(words)


def _job(argv: tuple[str, ...]) -> dict[str, object] | None:
    """The parse-only job of a command, or None for a program this test does not parse."""
    if argv[0] == "rein2":
        return {"module": "rein2_tiers.cli", "argv": list(argv[1:])}
    if argv[0] in ("python", "python3") and len(argv) > 1:
        if argv[1] == "-m" and len(argv) > 2 and argv[2].startswith("rein2_tiers"):
            return {"module": argv[2], "argv": list(argv[3:])}
        script = ROOT / argv[1]
        if argv[1].endswith(".py") and script.is_file() and "parse_args" in script.read_text():
            return {"script": str(script), "argv": list(argv[2:])}
    return None


def _static_problems(argv: tuple[str, ...]) -> list[str]:
    """What is wrong with a command without running anything: missing files, extras, modules."""
    problems = []
    outputs = {argv[i + 1] for i, word in enumerate(argv[:-1]) if word in ("-o", "--output", "--out")}
    for word in argv[1:]:
        if PLACEHOLDER.match(Path(word).name) or word in outputs:
            continue  # ``rein2 study run STUDY.yaml``: a synopsis, not a file
        if SOURCE.match(word) and not glob.glob(str(ROOT / word)):
            problems.append(f"{word} does not exist")
    if argv[:2] == ("pip", "install"):
        for extras in re.findall(r"^\.\[([^\]]*)\]$", " ".join(w for w in argv if w.startswith(".["))):
            unknown = {e.strip() for e in extras.split(",")} - EXTRAS
            problems += [f"pyproject.toml declares no extra {e!r}" for e in sorted(unknown)]
    if argv[0] in ("python", "python3") and argv[1:2] == ("-m",) and len(argv) > 2:
        if importlib.util.find_spec(argv[2].split(".")[0]) is None:
            problems.append(f"no module {argv[2]!r} after the test command's install")
    return problems


def _parse_all(shown: list[tuple[DocCommand, tuple[str, ...]]], tmp_path: Path) -> list[dict[str, object]]:
    jobs = tmp_path / "jobs.json"
    jobs.write_text(json.dumps([_job(argv) for _, argv in shown]))
    proc = subprocess.run(
        [sys.executable, str(PARSE_ONLY), str(jobs)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    results: list[dict[str, object]] = json.loads(proc.stdout.splitlines()[-1])
    return results


def problems(found: list[DocCommand], tmp_path: Path) -> list[str]:
    """One line per shown command that would not run as written (see the module docstring)."""
    out = []
    unwrapped = [(command, _unwrap(command.argv)) for command in found]
    unwrapped = [(command, argv) for command, argv in unwrapped if argv]
    for command, argv in unwrapped:
        out += [f"{command}: {problem}" for problem in _static_problems(argv)]
    parsed = [(command, argv) for command, argv in unwrapped if _job(argv) is not None]
    for (command, _), result in zip(parsed, _parse_all(parsed, tmp_path), strict=True):
        if not result["parsed"]:
            out.append(f"{command}: {result['error']}")
        for flag in result["empty"]:  # type: ignore[attr-defined]
            out.append(f"{command}: {flag} given bare parses to [] (nargs='*'): it selects nothing")
    return out


@pytest.mark.slow
def test_every_shown_command_parses_and_names_files_that_exist(tmp_path: Path) -> None:
    found = all_commands()
    assert len({c.argv[0] for c in found} & {"rein2", "python", "pip"}) == 3, "no commands found"
    assert problems(found, tmp_path) == []


def test_a_broken_command_is_named(tmp_path: Path) -> None:
    """A removed option, a missing file, a bare ``nargs="*"`` flag, an unknown extra and a renamed
    verb, each in a doc, are each named with the doc's line; a good command is not."""
    script = tmp_path / "tool.py"
    script.write_text(
        "import argparse\np = argparse.ArgumentParser()\np.add_argument('--pick', nargs='*', default=['a'])\n"
        "p.parse_args()\nraise SystemExit('ran past the parse')\n"
    )
    page = tmp_path / "page.md"
    page.write_text(
        "text\n\n```bash\n"
        "rein2 validate configs/cartpole_ppo_dqn.yaml   # fine\n"
        "rein2 train configs/cartpole_ppo_dqn.yaml --no-such-flag\n"
        "nice -n 5 rein2 validate configs/no_such.yaml\n"
        f"T={script} && python $T --pick\n"
        "pip install -e '.[test,nonesuch]'\n"
        "rein2 trian configs/cartpole_ppo_dqn.yaml\n"
        "```\n"
    )
    lines = problems(list(commands(page, tmp_path)), tmp_path)
    where = [line.split(": ", 1)[0] for line in lines]
    assert where == [f"page.md:{n}" for n in (6, 8, 5, 7, 9)], lines
    assert "configs/no_such.yaml does not exist" in lines[0] and "'nonesuch'" in lines[1]
    assert "--no-such-flag" in lines[2] and "--pick given bare parses to []" in lines[3]
    assert "invalid choice: 'trian'" in lines[4]
