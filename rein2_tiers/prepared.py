"""Load a saved SB3 agent (a prepared agent, or any SB3 zip) without running code from the file.

SB3's ``load`` unpickles parts of the zip's ``data`` (the policy class, spaces, schedules),
so a zip from elsewhere can run arbitrary code. By default rein2_tiers never unpickles:

1. ``data`` is read as plain JSON; the algorithm and policy class are recognised from its
   readable fields (the policy's module and ``__init__`` name, PPO-only keys);
2. the model is built afresh on the evaluation env, with ``policy_kwargs`` rebuilt from
   their readable form (lists and numbers, and ``torch.nn`` / ``torch.optim`` classes only);
3. only the weights are loaded (``set_parameters``: ``torch.load(weights_only=True)``).

A zip this cannot rebuild (a custom policy class, a custom activation) is refused with a
message; ``trust=True`` (``rein2 evaluate --trust``) uses SB3's own ``load`` instead.
"""

from __future__ import annotations

import ast
import importlib
import json
import re
import zipfile
from pathlib import Path
from typing import Any

import gymnasium as gym
from stable_baselines3.common.base_class import BaseAlgorithm
from torch import nn, optim

from rein2_tiers import registry
from rein2_tiers.errors import AgentFileError, one_line
from rein2_tiers.learners.quiet_torch import import_dynamo_quietly

import_dynamo_quietly()  # before any optimizer exists: no compile-cache folder in TMPDIR

_INIT_NAME = re.compile(r"<function (\w+)\.__init__ at")
_CLASS_REPR = re.compile(r"^<class '([\w.]+)'>$")
_MODULE_ALGOS = {
    "stable_baselines3.dqn.policies": "dqn",
    "stable_baselines3.sac.policies": "sac",
    "stable_baselines3.td3.policies": "td3",
}
TRUST_HINT = "if you trust the file, pass --trust (SB3's own load, which unpickles it)"
MAX_INFLATED = 1 << 30
"""Largest total inflated size of an agent zip's members (a prepared agent at the schema's largest
``net_arch`` is well below it): a zip bomb is refused from its directory, before anything inflates."""
MAX_DATA = 64 << 20
"""Largest ``data`` member (a JSON text of a few kB in practice)."""


def check_zip_sizes(archive: zipfile.ZipFile, path: Path, limit: int = MAX_INFLATED) -> None:
    """Refuse a zip whose members declare more than ``limit`` bytes inflated.

    ``zipfile`` never returns more than a member's declared size (a member that inflates past it
    fails its CRC check), so bounding the declared sizes bounds what reading can allocate.
    """
    total = sum(info.file_size for info in archive.infolist())
    if total > limit:
        raise AgentFileError(
            f"{path} inflates to {total:,} bytes; at most {limit:,} are read from an agent zip"
        )
    for info in archive.infolist():
        if info.filename == "data" and info.file_size > MAX_DATA:
            raise AgentFileError(f"{path}: its data is {info.file_size:,} bytes; at most {MAX_DATA:,}")


def read_data(path: Path) -> dict[str, Any]:
    """The zip's ``data`` entry as plain JSON (nothing is unpickled)."""
    if not path.is_file():
        raise AgentFileError(f"no prepared agent at {path}")
    try:
        with zipfile.ZipFile(path) as archive:
            check_zip_sizes(archive, path)
            names = archive.namelist()
            raw = archive.read("data") if "data" in names and "policy.pth" in names else None
        if raw is None:
            raise AgentFileError(f"{path} is not an SB3 model zip (it has no data / policy.pth)")
        data = json.loads(raw)
    except AgentFileError:
        raise
    except zipfile.BadZipFile:
        raise AgentFileError(f"{path} is not an SB3 model zip (not a zip file)") from None
    except (ValueError, UnicodeDecodeError) as err:
        raise AgentFileError(f"{path} is not an SB3 model zip (its data is not JSON: {err})") from None
    except RecursionError:
        raise AgentFileError(f"{path} is not an SB3 model zip (its data is nested too deeply)") from None
    if not isinstance(data, dict) or not isinstance(data.get("policy_class"), dict):
        raise AgentFileError(f"{path} is not an SB3 model zip (no policy_class in its data)")
    return data


def _policy_class_name(data: dict[str, Any]) -> tuple[str, str]:
    """(module, class name) of the saved policy class, from its readable fields."""
    policy = data["policy_class"]
    module = str(policy.get("__module__", ""))
    match = _INIT_NAME.match(str(policy.get("__init__", "")))
    return module, match.group(1) if match else ""


def detect_algo(data: dict[str, Any]) -> str:
    """The registered algorithm name for a zip's data: dqn, ppo, a2c, sac or td3."""
    module, _ = _policy_class_name(data)
    if module in _MODULE_ALGOS:
        return _MODULE_ALGOS[module]
    if module == "stable_baselines3.common.policies":  # actor-critic: PPO and A2C share it
        return "ppo" if "clip_range" in data or "n_epochs" in data else "a2c"
    raise AgentFileError(f"cannot tell which SB3 algorithm saved it (policy module {module!r}); pass --algo")


def _policy_class(algo_cls: type[BaseAlgorithm], data: dict[str, Any], path: Path) -> type:
    module, name = _policy_class_name(data)
    for cls in getattr(algo_cls, "policy_aliases", {}).values():
        if cls.__module__ == module and cls.__name__ == name:
            return cls
    raise AgentFileError(
        f"{path} uses the policy class {module}.{name}, which is not one of {algo_cls.__name__}'s "
        f"built-in policies; {TRUST_HINT}"
    )


def _torch_class(text: str) -> type | None:
    """``"<class 'torch.nn.modules.activation.Tanh'>"`` -> ``nn.Tanh``; only torch modules/optimizers."""
    match = _CLASS_REPR.match(text)
    if not match or not match.group(1).startswith("torch."):
        return None
    module, _, attr = match.group(1).rpartition(".")
    try:
        cls = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError):
        return None
    if isinstance(cls, type) and issubclass(cls, nn.Module | optim.Optimizer):
        return cls
    return None


def _policy_kwargs(data: dict[str, Any], path: Path) -> dict[str, Any]:
    raw = data.get("policy_kwargs") or {}
    if not isinstance(raw, dict):
        raise AgentFileError(f"{path}: policy_kwargs in its data is not a mapping")
    if ":serialized:" not in raw:
        return dict(raw)
    out: dict[str, Any] = {}
    for key, value in raw.items():
        if key in (":serialized:", ":type:"):
            continue
        if not isinstance(value, str):
            out[key] = value
            continue
        cls = _torch_class(value)
        if cls is not None:
            out[key] = cls
            continue
        try:
            out[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            raise AgentFileError(
                f"{path}: policy_kwargs.{key} = {value} cannot be rebuilt without unpickling; {TRUST_HINT}"
            ) from None
    return out


def _check_spaces(data: dict[str, Any], env: gym.Env, path: Path, env_id: str) -> None:
    for key, space in (("observation_space", env.observation_space), ("action_space", env.action_space)):
        saved = data.get(key)
        if not isinstance(saved, dict):
            continue
        saved_type = str(saved.get(":type:", ""))
        kind = type(space).__name__
        what = key.replace("_", " ")
        if f".{kind}'" not in saved_type:
            raise AgentFileError(f"{path} was saved for a {saved_type} {what}; {env_id} has {space}")
        shape = saved.get("_shape")
        if isinstance(shape, list) and tuple(shape) != space.shape:
            raise AgentFileError(f"{path} expects an {what} of shape {tuple(shape)}; {env_id} has {space}")
        if isinstance(space, gym.spaces.Discrete) and str(saved.get("n")) != str(int(space.n)):
            raise AgentFileError(f"{path} expects {saved.get('n')} actions; {env_id} has {space}")


def load_agent(
    path: str | Path, env: gym.Env, env_id: str, algo: str | None = None, *, trust: bool = False
) -> BaseAlgorithm:
    """An SB3 model with the zip's weights, built for ``env``; see the module docstring."""
    path = Path(path)
    if algo is not None and not registry.is_registered("algorithm", algo):
        known = ", ".join(registry.names("algorithm"))
        raise AgentFileError(f"unknown algorithm {algo!r} (--algo); known: {known}")
    data = read_data(path)
    detected = algo.lower() if algo is not None and trust else detect_algo(data)
    if algo is not None and algo.lower() != detected and {algo.lower(), detected} != {"td3", "ddpg"}:
        raise AgentFileError(f"{path} holds a {detected.upper()} agent, not {algo} (--algo); drop --algo")
    algo_cls = registry.resolve("algorithm", algo or detected)
    _check_spaces(data, env, path, env_id)
    if trust:
        try:
            return algo_cls.load(str(path), device="cpu")
        except Exception as err:  # SB3 raises many kinds on a foreign zip
            raise AgentFileError(one_line(f"SB3 cannot load {path}: {type(err).__name__}: {err}")) from None
    policy_cls = _policy_class(algo_cls, data, path)
    kwargs: dict[str, Any] = {"policy_kwargs": _policy_kwargs(data, path) or None, "device": "cpu"}
    if isinstance(data.get("use_sde"), bool) and data["use_sde"]:
        kwargs["use_sde"] = True
    if "buffer_size" in data:  # off-policy: no replay buffer is needed to act
        kwargs.update(buffer_size=1, learning_starts=0)
    try:
        model = algo_cls(policy_cls, env, **kwargs)
    except (TypeError, ValueError, AssertionError, RuntimeError) as err:
        raise AgentFileError(
            one_line(f"cannot rebuild the policy saved in {path}: {err}; {TRUST_HINT}")
        ) from None
    try:
        model.set_parameters(str(path), exact_match=False, device="cpu")
    except Exception as err:  # torch's weights_only unpickler and load_state_dict raise many kinds
        raise AgentFileError(
            one_line(f"the weights in {path} do not load: {type(err).__name__}: {err}")
        ) from None
    return model
