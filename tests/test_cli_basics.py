"""A newcomer's first commands: resume from the run directory alone, --version, -v, validate, study tune.

Every run is the tiny two-tier config through the real CLI (``cli.main``) and the real SB3.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import yaml
from conftest import ROOT, assert_same_files, tiny_dict

import rein2_tiers
from rein2_tiers import cli


def _config(tmp_path: Path, **train: object) -> Path:
    data = tiny_dict()
    data["train"].update(train)
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_resume_needs_only_the_run_directory_and_says_each_change(tmp_path: Path, capsys) -> None:
    """Started with --meta-steps and --seed, the run continues from ``--resume RUN`` alone with both;
    a longer run is said in one line, kept in config.json, and equals an uninterrupted run row for row."""
    config = _config(tmp_path, checkpoint_every=8)
    started = ["train", str(config), "--meta-steps", "8", "--seed", "1", "--out", str(tmp_path / "a")]
    assert cli.main(started) == 0
    run = tmp_path / "a" / "tiny"
    capsys.readouterr()
    assert cli.main(["train", "--resume", str(run)]) == 0  # finished: its own 8 steps, not the YAML's 16
    assert "is finished (8 meta-steps" in capsys.readouterr().out

    assert cli.main(["train", "--resume", str(run), "--meta-steps", "16"]) == 0
    assert "resume: meta_steps 8 -> 16\n" in capsys.readouterr().out
    assert json.loads((run / "config.json").read_text())["train"]["meta_steps"] == 16
    uninterrupted = ["train", str(config), "--meta-steps", "16", "--seed", "1", "--out", str(tmp_path / "b")]
    assert cli.main(uninterrupted) == 0
    assert_same_files(run, tmp_path / "b" / "tiny")

    (run / "result.json").unlink()  # unfinished again: status prints a command that works as printed
    capsys.readouterr()
    assert cli.main(["status", str(run)]) == 0
    assert f"continue it with: rein2 train --resume {run}\n" in capsys.readouterr().out


def test_a_change_the_checkpoint_forbids_is_one_line_naming_it(tmp_path: Path, capsys) -> None:
    config = _config(tmp_path, meta_steps=8, checkpoint_every=8)
    assert cli.main(["train", str(config), "--seed", "1", "--out", str(tmp_path)]) == 0
    run = tmp_path / "tiny"
    before = (run / "config.json").read_text()
    capsys.readouterr()
    assert cli.main(["train", str(config), "--resume", str(run), "--backend", "serial"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "was made with a different config: evaluation.backend ('vector' -> 'serial'); seed (1 -> 0)" in err
    assert f"to continue it as it was started: rein2 train --resume {run}" in err
    assert (run / "config.json").read_text() == before


def test_a_run_without_config_json_asks_for_its_config(tmp_path: Path, capsys) -> None:
    config = _config(tmp_path, meta_steps=8, checkpoint_every=8)
    assert cli.main(["train", str(config), "--out", str(tmp_path)]) == 0
    run = tmp_path / "tiny"
    (run / "config.json").unlink()
    capsys.readouterr()
    assert cli.main(["train", "--resume", str(run)]) == 2
    assert (
        f"give the config it was started with: rein2 train CONFIG --resume {run}" in capsys.readouterr().err
    )
    assert cli.main(["train", str(config), "--resume", str(run)]) == 0
    assert cli.main(["train"]) == 2
    assert "give a YAML config to train, or --resume RUN_DIR" in capsys.readouterr().err


def test_version(capsys) -> None:
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out == f"rein2 {rein2_tiers.__version__}\n"


def test_verbose_prints_sb3_tables_even_when_the_config_logs_only_csv(tmp_path: Path, capsys) -> None:
    config = _config(tmp_path, meta_steps=8, checkpoint_every=8)  # log_formats: [csv]
    assert cli.main(["train", str(config), "--out", str(tmp_path / "q")]) == 0
    assert "total_timesteps" not in capsys.readouterr().out
    assert cli.main(["train", str(config), "--out", str(tmp_path / "v"), "-v"]) == 0
    out = capsys.readouterr().out
    assert "rein2/" in out and "total_timesteps" in out


def test_validate_says_what_it_builds_on_a_terminal(monkeypatch, capsys) -> None:
    config = str(ROOT / "configs" / "tiny_two_tier.yaml")
    assert cli.main(["validate", config]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out.startswith("config OK: tiny_two_tier")  # piped: no chatter
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert cli.main(["validate", config]) == 0
    assert "building every learner with SB3 (nothing is trained or evaluated)" in capsys.readouterr().err


def test_tune_without_optuna_names_the_extra(tmp_path: Path) -> None:
    """Optuna made unimportable (``sys.modules['optuna'] = None``), as in a venv without [bench]:
    ``--help`` still works, and a search says in one line which extra to install."""

    def tune(*argv: str) -> subprocess.CompletedProcess[str]:
        script = (
            "import sys; sys.modules['optuna'] = None; from rein2_tiers.cli import main; "
            f"sys.exit(main(['study', 'tune', *{list(argv)!r}]))"
        )
        return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)

    helped = tune("--help")
    assert helped.returncode == 0 and "rein2 study tune" in helped.stdout
    out = tune(str(ROOT / "benchmarks" / "searches" / "tiny.yaml"), "--results", str(tmp_path))
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Optuna is not installed" in lines[0] and "[bench]" in lines[0]
    assert not any(tmp_path.iterdir())
