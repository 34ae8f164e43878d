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

    def __reduce__(self) -> tuple[type[ConfigError], tuple[str, str]]:
        """Rebuilt from both arguments: a race worker's error reaches the CLI as itself."""
        return type(self), (self.path, self.message)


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


class EvaluationStopped(KeyboardInterrupt):
    """A stop signal that an evaluation could not wait on (``evaluation.stop``); the trainer turns it
    into :class:`TrainingInterrupted`. ``phase``: where it came (``"export"``), None mid-training."""

    def __init__(self, signum: int, phase: str | None = None) -> None:
        self.signum, self.phase = signum, phase
        super().__init__(f"evaluation stopped by signal {signum}")


class TrainingInterrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped a run; its checkpoint (if any) is at ``meta_steps``.

    A ``KeyboardInterrupt`` (``except Exception`` does not swallow it); ``rein2 train`` prints, on
    one line, what was kept and the command that continues the run, and exits with 128 + the
    signal's number (130 for SIGINT, 143 for SIGTERM). ``meta_steps`` None: stopped before the
    first checkpoint (``--resume`` starts the run afresh in its directory); ``restart``: stopped
    before anything was written (the run directory is gone: run the same command again).
    """

    def __init__(
        self,
        signum: int,
        run_dir: str,
        meta_steps: int | None,
        *,
        when: str = "",
        cut: bool = False,
        restart: bool = False,
    ) -> None:
        import signal

        self.signum, self.run_dir, self.meta_steps = signum, run_dir, meta_steps
        self.restart = restart
        self.signal_name = signal.Signals(signum).name
        stopped = f"stopped by {self.signal_name}{when}"
        if restart:
            text = f"stopped by {self.signal_name} before the run started; nothing was written"
        elif meta_steps is None:
            text = f"{stopped} before the first checkpoint; nothing to keep yet"
        elif cut:
            text = f"{stopped}; last checkpoint at meta-step {meta_steps} in {run_dir}/checkpoint"
        else:
            text = f"{stopped} at meta-step {meta_steps}; checkpoint saved in {run_dir}/checkpoint"
        super().__init__(text)

    @property
    def exit_code(self) -> int:
        return 128 + self.signum
