"""Errors that reach users as one clear line, never as a traceback."""

from __future__ import annotations


class Rein2Error(Exception):
    """Base of every error the CLI turns into a one-line message and exit code 2."""


class ConfigError(Rein2Error, ValueError):
    """A configuration problem, located by the dotted YAML path of the culprit."""

    def __init__(self, path: str, message: str) -> None:
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}" if path else message)


class CheckpointError(Rein2Error):
    """A checkpoint that is missing, corrupt or belongs to another run."""


class EvaluationError(Rein2Error, ValueError):
    """A generated agent that cannot be evaluated (e.g. NaN actions or weights)."""


class DivergenceError(Rein2Error):
    """A meta-learner whose own SB3 update produced NaN or inf weights."""
