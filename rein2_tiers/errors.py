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


class UnknownNameError(Rein2Error, KeyError):
    """A name that is not in a registry (an algorithm, strategy or backend); a KeyError too."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class RunDirError(Rein2Error):
    """A run directory that cannot be used: not writable, in use by another process, finished."""


class AgentFileError(Rein2Error, ValueError):
    """A prepared-agent zip that cannot be loaded (not SB3, foreign env, unsafe without ``--trust``)."""


def one_line(text: str) -> str:
    """A message folded to one line (library errors such as torch's state-dict ones span several)."""
    return " ".join(part.strip() for part in text.splitlines() if part.strip())


class DivergenceError(Rein2Error):
    """A meta-learner whose own SB3 update produced NaN or inf weights."""


class TrainingInterrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped a run after it wrote a checkpoint at ``meta_steps``.

    A ``KeyboardInterrupt`` (``except Exception`` does not swallow it); ``rein2 train`` prints the
    ``--resume`` command and exits with 128 + the signal's number (130 for SIGINT, 143 for SIGTERM).
    """

    def __init__(self, signum: int, run_dir: str, meta_steps: int) -> None:
        import signal

        self.signum, self.run_dir, self.meta_steps = signum, run_dir, meta_steps
        self.signal_name = signal.Signals(signum).name
        super().__init__(
            f"stopped by {self.signal_name} at meta-step {meta_steps};"
            f" checkpoint saved in {run_dir}/checkpoint"
        )

    @property
    def exit_code(self) -> int:
        return 128 + self.signum
