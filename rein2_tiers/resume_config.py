"""What ``rein2 train --resume RUN_DIR`` continues: the run's own ``config.json``, plus checked changes.

The run directory knows its run: ``config.json`` holds the config it was started with, its
``--seed`` / ``--meta-steps`` / ``--backend`` overrides included. So ``--resume RUN_DIR`` alone
continues exactly that run. A config file or flags given with it are *changes*: a change the
checkpoint allows (``resume._FREE``: the run length, logging) is said in one line each
(``resume: meta_steps 400 -> 600``); any other is refused in one line naming every key, with
the command that continues the run as it was started.
"""

from __future__ import annotations

import shlex
from pathlib import Path

from rein2_tiers.config import RunConfig, load_config, parse_config
from rein2_tiers.config.load import load_json_file
from rein2_tiers.errors import ConfigError
from rein2_tiers.resume import _FREE, flat
from rein2_tiers.run import CONFIG_COPY, with_overrides
from rein2_tiers.rundir import check_resumable

_SILENT = {"train.out_dir", "train.log_formats"}
"""Free keys not worth a line: the run directory is fixed on resume, and ``-v`` picks stdout anew."""


def continue_command(run_dir: str | Path, *, verbose: bool = False) -> str:
    """The command that continues the run in ``run_dir`` as it was started (works as printed)."""
    parts = ["rein2", "train", "--resume", str(run_dir)]
    return shlex.join([*parts, "-v"] if verbose else parts)


def saved_config(run_dir: Path) -> RunConfig | None:
    """The run's ``config.json`` read by today's schema (None: a run made before it was saved)."""
    path = run_dir / CONFIG_COPY
    if not path.is_file():
        return None
    try:
        data = load_json_file(path, "saved config")
    except ConfigError as err:
        raise ConfigError(str(path), f"the run's saved config cannot be read ({err})") from None
    try:
        return parse_config(data)
    except ConfigError as err:
        raise ConfigError(str(path), f"the run's saved config is no longer valid: {err}") from None


def _shown(key: str) -> str:
    return key.removeprefix("train.") if key.startswith("train.") else key


def resume_config(
    run_dir: str | Path,
    config: str | Path | None = None,
    *,
    seed: int | None = None,
    meta_steps: int | None = None,
    backend: str | None = None,
    verbose: bool = False,
) -> tuple[RunConfig, list[str]]:
    """The config to resume ``run_dir`` with, and one line per change it makes to the run.

    ``config`` and the flags are changes to the run's saved config; one the checkpoint does not
    allow is a ConfigError naming each key (old -> new). A run without ``config.json`` (made by
    an earlier rein2_tiers) needs ``config``: then the checkpoint's fingerprint alone guards it.
    """
    run_dir = Path(run_dir)
    check_resumable(run_dir)
    saved = saved_config(run_dir)
    if saved is None and config is None:
        raise ConfigError(
            "--resume",
            f"{run_dir} has no {CONFIG_COPY} (a run started by an earlier rein2_tiers): give the config "
            f"it was started with: rein2 train CONFIG --resume {run_dir}",
        )
    start = load_config(config) if config is not None else saved
    assert start is not None
    cfg = with_overrides(
        start, seed=seed, meta_steps=meta_steps, backend=backend, quiet=not verbose, verbose=verbose
    )
    if saved is None:
        return cfg, []
    old, new = flat(saved.model_dump(mode="json")), flat(cfg.model_dump(mode="json"))
    free = {f"{section}.{key}" for section, keys in _FREE.items() for key in keys}
    changed = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
    refused = [k for k in changed if not any(k == f or k.startswith(f + ".") for f in free)]
    if refused:
        shown = "; ".join(f"{k} ({old.get(k)!r} -> {new.get(k)!r})" for k in refused[:5])
        more = f"; and {len(refused) - 5} more" if len(refused) > 5 else ""
        allowed = ", ".join(sorted(_shown(f) for f in free - _SILENT))
        raise ConfigError(
            "--resume",
            f"checkpoint in {run_dir / 'checkpoint'} was made with a different config: {shown}{more} "
            f"(a resumed run may change only {allowed}); "
            f"to continue it as it was started: {continue_command(run_dir)}",
        )
    lines = [
        f"{_shown(k)} {old.get(k)!r} -> {new.get(k)!r}"
        for k in changed
        if not any(k == s or k.startswith(s + ".") for s in _SILENT)
    ]
    return cfg, lines
