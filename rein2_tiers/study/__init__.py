"""Studies: configs x variants x seeds, trained in parallel (processes or Ray), resumable, reported.

``rein2 study run | status | report | plot STUDY.yaml`` on the command line; in Python::

    from rein2_tiers.study import run_study, open_study
    out, outcome = run_study("benchmarks/studies/cartpole_quick.yaml", workers=2)

Modules, by seam: ``schema`` (the study file), ``overrides`` (dotted paths into a config),
``trials`` (expansion, hash, lock, status), ``format`` (the trial files on disk), ``metrics``
(snapshot windows, downsampled CSV), ``runner`` (one trial; local processes), ``cluster`` (Ray
tasks, re-queued when a node is lost), ``report`` / ``factory`` (the markdown reports), ``api``;
``search`` / ``tune`` (``rein2 study tune``: an Optuna search over a study's overrides, docs/guide/tuning.md);
``transfer`` / ``transfer_run`` (``kind: transfer`` files: one call of a registered function per trial).
Names load lazily (PEP 562), so ``rein2_tiers.study.format`` stays as light as ``rein2 plot``.
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "StudyFile": "rein2_tiers.study.schema",
    "TrialGroup": "rein2_tiers.study.schema",
    "load_study": "rein2_tiers.study.schema",
    "apply_override": "rein2_tiers.study.overrides",
    "Trial": "rein2_tiers.study.trials",
    "TrialBusy": "rein2_tiers.study.trials",
    "build_trials": "rein2_tiers.study.trials",
    "config_hash": "rein2_tiers.study.trials",
    "trial_status": "rein2_tiers.study.trials",
    "summarise_leaf": "rein2_tiers.study.metrics",
    "downsample": "rein2_tiers.study.metrics",
    "run_trial": "rein2_tiers.study.runner",
    "run_trials": "rein2_tiers.study.runner",
    "make_report": "rein2_tiers.study.report",
    "OpenStudy": "rein2_tiers.study.api",
    "open_study": "rein2_tiers.study.api",
    "run_study": "rein2_tiers.study.api",
    "report_study": "rein2_tiers.study.api",
    "study_status": "rein2_tiers.study.api",
    "load_search": "rein2_tiers.study.search",
    "tune": "rein2_tiers.study.tune",
}
__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'rein2_tiers.study' has no attribute {name!r}")
    return getattr(importlib.import_module(_LAZY[name]), name)
