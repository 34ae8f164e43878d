"""Check one node's learner settings against the SB3 algorithm before anything is built.

pydantic checks the shape of ``learner`` (``kwargs`` is a free mapping); this module checks
what SB3 and torch would refuse later with a traceback, or accept and misbehave on: keyword
names against the algorithm's real constructor signature (and ``policy_kwargs`` against the
policy's), known ranges (``gamma`` in [0, 1], ``n_steps`` in [1, 10**6], ``learning_rate`` in (0, 10], ...),
layer sizes, and Python objects that a YAML file cannot hold. SB3 is imported lazily, only
when a check runs; the last line of defence is ``build_model``, which turns whatever the
constructor still refuses into a ``ConfigError`` with the same YAML path.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from typing import Any

from rein2_tiers import registry
from rein2_tiers.config.schema import LearnerConfig
from rein2_tiers.errors import ConfigError

Check = Callable[[Any], str | None]
"""A range check: None when the value is fine, else what is wrong (``must be > 0``)."""

RESERVED = {
    "policy": "set it with learner.policy",
    "env": "the env comes from the hierarchy",
    "seed": "models are seeded from the run's seed (top-level seed)",
    "device": "rein2_tiers runs on the CPU",
    "_init_setup_model": "it is internal to SB3",
}
"""Constructor arguments that rein2_tiers sets itself."""

OBJECT_KEYS = {"rollout_buffer_class", "replay_buffer_class", "action_noise"}
POLICY_OBJECT_KEYS = {"activation_fn", "features_extractor_class", "optimizer_class"}
"""Arguments that take a Python class or object: settable from the Python API, not from YAML."""


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _number(low: float | None = None, high: float | None = None, *, strict_low: bool = False) -> Check:
    def check(value: Any) -> str | None:
        if not _is_number(value):
            return f"must be a finite number, got {value!r}"
        if low is not None and (value <= low if strict_low else value < low):
            return f"must be {'>' if strict_low else '>='} {low:g}, got {value!r}"
        if high is not None and value > high:
            return f"must be <= {high:g}, got {value!r}"
        return None

    return check


def _integer(low: int, high: int | None = None, *, also: int | None = None) -> Check:
    def check(value: Any) -> str | None:
        if not isinstance(value, int) or isinstance(value, bool):
            return f"must be an integer, got {value!r}"
        if value == also:
            return None
        extra = f" (or {also})" if also is not None else ""
        if value < low:
            return f"must be an integer >= {low}{extra}, got {value!r}"
        if high is not None and value > high:
            return f"must be an integer <= {high:,}{extra}, got {value!r}"
        return None

    return check


def _boolean(value: Any) -> str | None:
    return None if isinstance(value, bool) else f"must be true or false, got {value!r}"


def _optional(check: Check) -> Check:
    return lambda value: None if value is None else check(value)


def _train_freq(value: Any) -> str | None:
    if isinstance(value, list | tuple):
        if len(value) == 2 and _integer(1, COUNT)(value[0]) is None and value[1] in ("step", "episode"):
            return None
        return f"must be an integer >= 1 or [n, 'step' | 'episode'] (n <= {COUNT:,}), got {value!r}"
    return _integer(1, COUNT)(value)


def _auto_or(check: Check) -> Check:
    """SAC's ``ent_coef`` / ``target_entropy``: ``auto``, ``auto_0.1`` or a number."""

    def parse(value: Any) -> str | None:
        if isinstance(value, str) and (value == "auto" or value.startswith("auto_")):
            return (
                None
                if value == "auto" or _is_float(value[5:])
                else f"must be 'auto' or 'auto_<x>', got {value!r}"
            )
        return check(value)

    return parse


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


_UNIT = _number(0.0, 1.0)
MAX_LEARNING_RATE = 10.0
"""Largest learning rate: past it every optimizer step overflows float32 (1e30 crashed mid-run)."""
COUNT = 1_000_000
"""Upper bound of a size or count setting (``n_steps``, ``batch_size``, ``train_freq`` ...): a meta-step
costs whole inner episodes, so real values are in the tens or thousands; this keeps a typo from
allocating gigabytes or running for days (the run's memory is estimated as a whole besides)."""
REPEATS = 1_000
"""Upper bound of a per-update repetition (``n_epochs``, ``gradient_steps``, ``policy_delay``)."""
RANGES: dict[str, Check] = {
    "learning_rate": _number(0.0, MAX_LEARNING_RATE, strict_low=True),
    "gamma": _UNIT,
    "gae_lambda": _UNIT,
    "tau": _UNIT,
    "exploration_fraction": _UNIT,
    "exploration_initial_eps": _UNIT,
    "exploration_final_eps": _UNIT,
    "n_steps": _integer(1, COUNT),
    "batch_size": _integer(1, COUNT),
    "n_epochs": _integer(1, REPEATS),
    "buffer_size": _integer(1, 10 * COUNT),
    "learning_starts": _integer(0, 100 * COUNT),
    "gradient_steps": _integer(1, REPEATS, also=-1),
    "target_update_interval": _integer(1, 100 * COUNT),
    "policy_delay": _integer(1, REPEATS),
    "stats_window_size": _integer(1, COUNT),
    "sde_sample_freq": _integer(1, COUNT, also=-1),
    "verbose": _integer(0, 2),
    "train_freq": _train_freq,
    "clip_range": _number(0.0, 1e3, strict_low=True),
    "clip_range_vf": _optional(_number(0.0, 1e3, strict_low=True)),
    "target_kl": _optional(_number(0.0, 1e3, strict_low=True)),
    "ent_coef": _auto_or(_number(0.0, 1e3)),
    "target_entropy": _auto_or(_number(-1e6, 1e6)),
    "vf_coef": _number(0.0, 1e3),
    "max_grad_norm": _number(0.0, 1e6, strict_low=True),
    "target_policy_noise": _number(0.0, 1e3),
    "target_noise_clip": _number(0.0, 1e3),
    "rms_prop_eps": _number(0.0, 1.0, strict_low=True),
    "use_rms_prop": _boolean,
    "normalize_advantage": _boolean,
    "use_sde": _boolean,
    "use_sde_at_warmup": _boolean,
    "optimize_memory_usage": _boolean,
    "tensorboard_log": _optional(lambda v: None if isinstance(v, str) else f"must be a path, got {v!r}"),
    "rollout_buffer_kwargs": _optional(
        lambda v: None if isinstance(v, dict) else f"must be a mapping, got {v!r}"
    ),
    "replay_buffer_kwargs": _optional(
        lambda v: None if isinstance(v, dict) else f"must be a mapping, got {v!r}"
    ),
}
"""Known SB3 arguments and what values they take (from SB3's docs and constructor asserts)."""

POLICY_RANGES: dict[str, Check] = {
    "ortho_init": _boolean,
    "use_sde": _boolean,
    "full_std": _boolean,
    "use_expln": _boolean,
    "squash_output": _boolean,
    "share_features_extractor": _boolean,
    "normalize_images": _boolean,
    "log_std_init": _number(-20.0, 20.0),  # a std of exp(+-20) already over/underflows float32 steps
    "n_critics": _integer(1, 100),
    "n_quantiles": _integer(1, 10_000),
}


def _parameters(func: Any, skip: set[str]) -> tuple[list[str], bool]:
    """(keyword names a callable takes, minus ``skip``; whether it takes ``**kwargs``)."""
    params = inspect.signature(func).parameters.values()
    names = [p.name for p in params if p.name not in skip and p.kind is not p.VAR_KEYWORD]
    return names, any(p.kind is p.VAR_KEYWORD for p in params)


def _unknown(key: str, owner: str, known: list[str]) -> str:
    return f"{owner} takes no argument {key!r}; it takes: {', '.join(sorted(known))}"


def check_net_arch(value: Any, path: str) -> None:
    """``[64, 64]`` (or, for actor-critic policies, ``{pi: [...], vf: [...]}``): every size >= 1."""
    if isinstance(value, dict):
        for head, sizes in value.items():
            check_net_arch(sizes, f"{path}.{head}")
        return
    if not isinstance(value, list | tuple):
        raise ConfigError(path, f"must be a list of layer sizes, got {value!r}")
    for i, size in enumerate(value):
        problem = _integer(1)(size)
        if problem:
            raise ConfigError(f"{path}[{i}]", f"a layer size {problem}")


def _is_yaml_value(value: Any) -> bool:
    return isinstance(value, str | int | float | bool | list | dict)


def check_learner(cfg: LearnerConfig, path: str = "learner") -> None:
    """Raise ``ConfigError`` (``path.kwargs.<key>: ...``) for anything SB3 would refuse or misuse."""
    algo_cls = registry.resolve("algorithm", cfg.algo)
    name = getattr(algo_cls, "__name__", cfg.algo)
    aliases: dict[str, Any] = dict(getattr(algo_cls, "policy_aliases", {}) or {})
    if aliases and cfg.policy not in aliases:
        raise ConfigError(
            f"{path}.policy", f"{name} has no policy {cfg.policy!r}; known: {', '.join(sorted(aliases))}"
        )
    if cfg.net_arch is not None:
        check_net_arch(list(cfg.net_arch), f"{path}.net_arch")
    known, open_ended = _parameters(algo_cls.__init__, {"self", "policy", "env"})
    for key, value in cfg.kwargs.items():
        where = f"{path}.kwargs.{key}"
        if key in RESERVED:
            raise ConfigError(where, f"rein2_tiers sets {key!r} itself: {RESERVED[key]}")
        if key not in known and not open_ended:
            raise ConfigError(where, _unknown(key, name, [k for k in known if k not in RESERVED]))
        if key in OBJECT_KEYS and value is not None and _is_yaml_value(value):
            raise ConfigError(where, "takes a Python object; set it from the Python API, not from YAML")
        check = RANGES.get(key)
        problem = check(value) if check is not None and not callable(value) else None  # a schedule
        if problem:
            raise ConfigError(where, problem)
    policy_kwargs = cfg.kwargs.get("policy_kwargs")
    if policy_kwargs is not None:
        policy_cls = aliases.get(cfg.policy)
        _check_policy_kwargs(policy_kwargs, policy_cls, cfg, f"{path}.kwargs.policy_kwargs")


def _check_policy_kwargs(kwargs: Any, policy_cls: Any, cfg: LearnerConfig, path: str) -> None:
    if not isinstance(kwargs, dict):
        raise ConfigError(path, f"must be a mapping, got {kwargs!r}")
    if "net_arch" in kwargs and cfg.net_arch is not None:
        raise ConfigError(
            f"{path}.net_arch", "give net_arch once: learner.net_arch or policy_kwargs.net_arch"
        )
    known: list[str] = []
    open_ended = True
    if policy_cls is not None:
        known, open_ended = _parameters(
            policy_cls.__init__, {"self", "observation_space", "action_space", "lr_schedule"}
        )
    for key, value in kwargs.items():
        where = f"{path}.{key}"
        if not open_ended and key not in known:
            raise ConfigError(where, _unknown(key, policy_cls.__name__, known))
        if key == "net_arch":
            check_net_arch(value, where)
        elif key in POLICY_OBJECT_KEYS and _is_yaml_value(value):
            raise ConfigError(where, "takes a Python class; set it from the Python API, not from YAML")
        elif key in POLICY_RANGES and (problem := POLICY_RANGES[key](value)):
            raise ConfigError(where, problem)
