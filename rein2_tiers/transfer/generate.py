"""``rein2 generate``: a trained conditioned top gives a task of its family a prepared agent.

The task (an env id of the top's family, and its kwargs) is checked first, then the race of
``transfer.adapt`` runs with its default settings: the task's probe (charged) and the top's
zero-shot agent, confirmed on 100 fresh episodes; if that fails, screened candidates from the top's
policy, then the top keeps learning on the task, all within ``budget`` inner steps. The agent (the
first confirmed solver, else the best agent confirmed) is saved as a plain SB3 DQN zip, the form of
``rein2 train``'s prepared agents: ``DQN.load`` loads it and ``learn`` fine-tunes it.

Nothing is written unless the whole generation succeeds (the zip appears at once, renamed into place).
"""

from __future__ import annotations

import json
import os
import time
import warnings
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym

from rein2_tiers.errors import ConfigError, Rein2Error
from rein2_tiers.evaluation import make_backend
from rein2_tiers.hierarchy import leaves
from rein2_tiers.inner.families import bare_id, check_kwargs, family_of
from rein2_tiers.training.export import save_agent
from rein2_tiers.transfer.adapt import Adapt, race_adaptive
from rein2_tiers.transfer.build import family, task_config
from rein2_tiers.transfer.top_file import TopFile, read_top
from rein2_tiers.wiring import build_system

DEFAULT_BUDGET = 20_000
"""Inner steps on the task (the held-out race study's budget, docs/record/transfer.md)."""


@dataclass
class GenerateResult:
    """What ``generate`` made: the agent's zip, the inner steps spent, and whether it is a solver."""

    path: Path
    top: str
    env_id: str
    kwargs: dict[str, Any]
    seed: int
    budget: int
    inner_steps: int
    """Inner steps charged on the task: the probe and every screening episode (not the confirmations)."""
    solved: bool
    """The agent scored >= the env's ``reward_threshold`` on its 100 fresh confirmation episodes."""
    how: str
    """``zero-shot``, ``candidate`` (adaptation), ``continued`` (the top kept learning) or ``none``."""
    score: float
    """The agent's mean return on its confirmation episodes (``seeds``)."""
    threshold: float
    zero_shot_score: float
    seeds: list[int] = field(repr=False)
    confirmations: int = 0
    seconds: float = 0.0

    def summary(self) -> str:
        verdict = "a confirmed solver" if self.solved else "NOT a confirmed solver"
        task = f"{self.env_id} {json.dumps(self.kwargs)}"
        return (
            f"generated {self.path} for {task} with top {self.top} (seed {self.seed}): {verdict} "
            f"({self.score:.2f} over {len(self.seeds)} fresh episodes, threshold {self.threshold:g}; "
            f"how: {self.how}); {self.inner_steps:,} inner steps spent of {self.budget:,}; "
            f"{self.seconds:.1f} s"
        )

    def as_dict(self) -> dict[str, Any]:
        return asdict(self) | {"path": str(self.path)}


def parse_task(text: str) -> tuple[str, dict[str, Any]]:
    """``"ENV_ID"`` or ``"ENV_ID:{JSON kwargs}"`` -> (env id, kwargs); the JSON starts at the first ``{``."""
    env_id, brace, rest = text.partition("{")
    if not brace:
        return text.strip(), {}
    if not env_id.rstrip().endswith(":"):
        raise ConfigError("--task", f"expected ENV_ID:{{JSON kwargs}}, got {text!r}")
    try:
        kwargs = json.loads(brace + rest)
    except json.JSONDecodeError as err:
        raise ConfigError("--task", f"malformed JSON kwargs {brace + rest!r}: {err.msg}") from None
    if not isinstance(kwargs, dict):
        raise ConfigError("--task", f"the kwargs must be a JSON object, got {brace + rest!r}")
    return env_id.rstrip()[:-1].strip(), kwargs


def check_task(top: TopFile, env_id: str, kwargs: Mapping[str, Any]) -> str:
    """The family env id of a task the top can generate for; a ``ConfigError`` naming the problem."""
    want = family(top.cfg).env_id
    try:
        fam = family_of(env_id)
    except ConfigError:
        raise ConfigError(
            "--task", f"{env_id!r} is not a task of top {top.name!r}: it generates for {want}"
        ) from None
    if fam.env_id != want:
        raise ConfigError("--task", f"{env_id!r} is not a task of top {top.name!r}: it generates for {want}")
    try:
        check_kwargs(fam, kwargs)
        gym.make(fam.env_id, **kwargs).close()  # the env's own checks: positive physics, +-1 signs
    except ConfigError as err:
        raise ConfigError("--task", f"{fam.env_id} {err.message}") from None
    except (TypeError, ValueError) as err:
        raise ConfigError("--task", f"{fam.env_id} {json.dumps(dict(kwargs))}: {err}") from None
    return fam.env_id


def _check_out(out: Path) -> None:
    if out.suffix != ".zip":
        raise ConfigError("-o/--output", f"{str(out)!r} must end in .zip (an SB3 agent zip)")
    if not out.parent.is_dir():
        raise ConfigError("-o/--output", f"folder {str(out.parent)!r} of {str(out)!r} does not exist")
    if out.is_dir():
        raise ConfigError("-o/--output", f"{str(out)!r} is a folder, not a file")


def generate(
    top: str | Path | TopFile,
    task: str | Mapping[str, Any],
    *,
    out: str | Path = "agent.zip",
    seed: int = 0,
    budget: int = DEFAULT_BUDGET,
    backend: str = "vector",
) -> GenerateResult:
    """A prepared agent for ``task`` from a trained conditioned ``top``, saved at ``out``.

    Args:
        top: a bundled top's name (``cartpole-family``, ``acrobot-family``), a top directory
            (``rein2 export-top``), a ``transfer-tops`` study-function top zip, or a ``TopFile``.
        task: ``"ENV_ID[:JSON kwargs]"`` or the kwargs of the top's family env.
        out: the agent zip to write (``.zip``, in a folder that exists).
        seed: seeds the task's leaf, its probe, screening and confirmation episodes.
        budget: inner steps the task may cost (> 0).
        backend: the evaluation backend.

    Example:
        >>> task = 'CartPoleFamily-v0:{"force_sign": -1}'
        >>> r = generate("cartpole-family", task, out="a.zip")  # doctest: +SKIP
        >>> r.solved, r.inner_steps  # doctest: +SKIP
    """
    start = time.time()
    out = Path(out)
    if isinstance(budget, bool) or not isinstance(budget, int) or budget <= 0:
        raise ConfigError("--budget", f"must be a positive number of inner steps, got {budget!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("--seed", f"must be an integer >= 0, got {seed!r}")
    _check_out(out)
    loaded = top if isinstance(top, TopFile) else read_top(top)
    if isinstance(task, str):
        env_id, kwargs = parse_task(task)
    else:
        env_id, kwargs = family(loaded.cfg).env_id, dict(task)
    env_id = check_task(loaded, bare_id(env_id), kwargs)
    evaluator = make_backend(backend)
    try:
        race = race_adaptive(loaded.cfg, loaded.parameters, kwargs, seed, budget, evaluator, Adapt())
        assert race.agent is not None  # the zero-shot agent is always confirmed
        with warnings.catch_warnings():  # its own meta-learner (unused) may warn about batch sizes
            warnings.simplefilter("ignore", UserWarning)
            system = build_system(task_config(loaded.cfg.run, kwargs, seed), evaluator)
    finally:
        evaluator.close()
    (leaf,) = leaves(system.graph)
    tmp = out.with_name(f".{out.stem}.{os.getpid()}.tmp.zip")
    try:
        configured = system.graph.nodes[leaf]["config"].learner.kwargs
        save_agent(system.learners[leaf], race.agent.weights, tmp, configured)
        os.replace(tmp, out)
    except OSError as err:
        raise Rein2Error(f"cannot write {out}: {err.strerror}") from None
    finally:
        tmp.unlink(missing_ok=True)
    return GenerateResult(
        path=out,
        top=loaded.name,
        env_id=env_id,
        kwargs=kwargs,
        seed=seed,
        budget=budget,
        inner_steps=race.charged,
        solved=race.agent.solved,
        how=race.how,
        score=race.agent.score,
        threshold=family(loaded.cfg).threshold,
        zero_shot_score=race.zero_shot_score,
        seeds=race.agent.seeds,
        confirmations=len(race.confirmations),
        seconds=time.time() - start,
    )


__all__ = ["DEFAULT_BUDGET", "GenerateResult", "check_task", "generate", "parse_task"]
