"""A trained conditioned top as two plain files, and the tops that ship inside the package.

A top directory holds ``top.json`` (its transfer config, where it came from) and ``top.npz`` (its
SB3 parameters: the policy's state dict and its optimizer's state, as numpy arrays). Both are read
without unpickling (``json``; ``numpy.load(allow_pickle=False)``), so a top from elsewhere cannot
run code. The optimizer state is kept so that a top that keeps learning on a new task (the race's
repair) continues exactly as the SB3 zip it came from would.

``read_top`` accepts the name of a bundled top (``rein2_tiers/tops/<name>/``), a top directory, the
run directory of a conditioned top trained by ``rein2 train`` (or its ``models/<top>.zip``), or a top zip of
the ``transfer-tops`` study function (``<dir>/models/seed<S>.zip``, whose record ``<dir>/seed<S>.json``
names its config); ``write_top`` writes a top directory.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from rein2_tiers.errors import AgentFileError, ConfigError, one_line
from rein2_tiers.inner.context import context_size
from rein2_tiers.prepared import detect_algo, read_data
from rein2_tiers.resume_config import saved_config
from rein2_tiers.transfer.build import TransferConfig, load_transfer, transfer_view

FORMAT = "rein2-conditioned-top"
VERSION = 1
CONFIG_FILE, ARRAYS_FILE = "top.json", "top.npz"
BUNDLED = Path(__file__).resolve().parents[1] / "tops"
"""The bundled tops: one top directory per name."""
Parameters = dict[str, dict[str, Any]]
"""SB3's ``get_parameters()`` form: ``{"policy": state dict, "policy.optimizer": state dict}``."""


@dataclass(frozen=True)
class TopFile:
    """A trained top: its config, its SB3 parameters and its record (seed, meta-steps, cost, source)."""

    name: str
    cfg: TransferConfig
    parameters: Parameters = field(repr=False)
    record: dict[str, Any] = field(default_factory=dict)


def bundled_names() -> list[str]:
    """The names of the tops that ship with the package."""
    return (
        sorted(p.name for p in BUNDLED.iterdir() if (p / CONFIG_FILE).is_file()) if BUNDLED.is_dir() else []
    )


def read_top(ref: str | Path) -> TopFile:
    """The top named by ``ref``: a bundled name, a top directory or a transfer-study top zip."""
    path = Path(ref)
    if path.is_dir() and (path / "config.json").is_file():
        return _read_run(path)
    if path.is_dir():
        return _read_dir(path, str(path))
    if path.is_file():
        return _read_zip(path)
    if str(ref) in bundled_names():
        return _read_dir(BUNDLED / str(ref), str(ref))
    known = ", ".join(bundled_names()) or "none"
    raise AgentFileError(f"no top {str(ref)!r}: not a file, a directory or a bundled top ({known})")


def _read_dir(path: Path, name: str) -> TopFile:
    meta_path, arrays_path = path / CONFIG_FILE, path / ARRAYS_FILE
    if not meta_path.is_file() or not arrays_path.is_file():
        raise AgentFileError(f"{path} is not a top directory (it needs {CONFIG_FILE} and {ARRAYS_FILE})")
    try:
        meta = json.loads(meta_path.read_text())
        if meta.get("format") != FORMAT or meta.get("version") != VERSION:
            raise AgentFileError(f"{meta_path} is not a {FORMAT} file of version {VERSION}")
        cfg = TransferConfig.model_validate(meta["config"])
        with np.load(arrays_path, allow_pickle=False) as arrays:
            tensors = {key: torch.from_numpy(np.array(arrays[key])) for key in arrays.files}
        parameters = _unflatten(tensors, meta["optimizer_groups"])
    except AgentFileError:
        raise
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise AgentFileError(one_line(f"{path} is not a readable top: {type(err).__name__}: {err}")) from None
    return TopFile(name, cfg, parameters, dict(meta.get("record", {})))


def _read_run(run_dir: Path, model: Path | None = None) -> TopFile:
    """A conditioned top trained by ``rein2 train``: its run's ``config.json`` and ``models/<top>.zip``
    (or ``model``, a zip of that run's models folder)."""
    from stable_baselines3.common.save_util import load_from_zip_file

    run = saved_config(run_dir)
    assert run is not None  # the caller checked that config.json exists
    cfg = transfer_view(run)
    top = next(n.id for n in run.hierarchy.nodes if n.env is None)
    model = model or run_dir / "models" / f"{top}.zip"
    if not (run_dir / "result.json").is_file() or not model.is_file():
        raise AgentFileError(f"{run_dir} is not a finished run: no result.json or models/{top}.zip")
    read_data(model)  # an SB3 zip (plain JSON; nothing unpickled)
    try:
        _, params, _ = load_from_zip_file(model, load_data=False, device="cpu")
    except Exception as err:  # torch's weights-only unpickler raises many kinds
        raise AgentFileError(one_line(f"the tensors of {model} do not load: {err}")) from None
    result = json.loads((run_dir / "result.json").read_text())
    record = {"seed": run.seed, "meta_steps": result.get("meta_steps"), "source": str(run_dir)}
    record["pretrain_inner_steps"] = result.get("inner_steps")
    return TopFile(run_dir.name, cfg, params, record)  # type: ignore[arg-type]


def _read_zip(path: Path) -> TopFile:
    """A ``transfer-tops`` top: its zip's tensors (weights only) and its record's config."""
    from stable_baselines3.common.save_util import load_from_zip_file

    data = read_data(path)  # an SB3 zip (plain JSON; nothing unpickled)
    if path.parent.name == "models" and (path.parent.parent / "config.json").is_file():
        return _read_run(path.parent.parent, path)  # a rein2 train run's top zip
    record_path = path.parent.parent / f"{path.stem}.json"
    if not record_path.is_file():
        raise AgentFileError(
            f"{path} is not a conditioned top: no record {record_path} beside its models folder "
            "(the transfer-tops study function writes both)"
        )
    record = json.loads(record_path.read_text())
    if "config" not in record or any(v is not None for v in record.get("overrides", {}).values()):
        raise AgentFileError(
            f"{record_path} names no config, or varies it (overrides): cannot rebuild the top"
        )
    cfg = load_transfer(_find_config(str(record["config"]), path))
    meta = next(n for n in cfg.run.hierarchy.nodes if n.env is None)
    algo = detect_algo(data)
    shape = (data.get("observation_space") or {}).get("_shape")
    expected = [context_size(cfg.context, _leaf_id(cfg))] if cfg.context != "zeros" else None
    if algo != meta.learner.algo or (expected is not None and shape != expected):
        raise AgentFileError(
            f"{path} is a {algo} model observing {shape}; its config wants {meta.learner.algo} {expected}"
        )
    try:
        _, params, _ = load_from_zip_file(path, load_data=False, device="cpu")
    except Exception as err:  # torch's weights-only unpickler raises many kinds
        raise AgentFileError(one_line(f"the tensors of {path} do not load: {err}")) from None
    keep = ("seed", "meta_steps", "pretrain_inner_steps", "held_out_mean", "held_out_solved", "config")
    info = {k: record[k] for k in keep if k in record} | {"source": str(path)}
    # SB3 types the dict as tensors; it is one state dict per module (policy, its optimizer).
    return TopFile(path.stem, cfg, params, info)  # type: ignore[arg-type]


def _leaf_id(cfg: TransferConfig) -> str:
    return next(str(n.env.id) for n in cfg.run.hierarchy.nodes if n.env is not None)


def _find_config(recorded: str, zip_path: Path) -> Path:
    """The recorded config path: as given, or relative to a folder above the zip (the repo root)."""
    for base in (Path.cwd(), *zip_path.resolve().parents):
        if (base / recorded).is_file():
            return base / recorded
    raise ConfigError("config", f"the config {recorded!r} recorded for {zip_path} is not found")


def write_top(top: TopFile, out: Path) -> None:
    """``out/top.json`` + ``out/top.npz`` (``out`` is created; its old top files are replaced)."""
    out.mkdir(parents=True, exist_ok=True)
    arrays, groups = _flatten(top.parameters)
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "config": top.cfg.model_dump(mode="json"),
        "record": top.record,
        "optimizer_groups": groups,
    }
    np.savez_compressed(out / ARRAYS_FILE, **arrays)  # type: ignore[arg-type]  # numpy's stub: allow_pickle
    (out / CONFIG_FILE).write_text(json.dumps(meta, indent=1) + "\n")


def _flatten(parameters: Parameters) -> tuple[dict[str, np.ndarray], list[dict[str, Any]]]:
    """``policy/<name>`` and ``optimizer/<index>/<key>`` arrays, and the optimizer's param groups."""
    arrays = {f"policy/{k}": v.detach().cpu().numpy() for k, v in parameters["policy"].items()}
    optimizer = parameters.get("policy.optimizer", {"state": {}, "param_groups": []})
    for index, state in optimizer["state"].items():
        for key, value in state.items():
            arrays[f"optimizer/{index}/{key}"] = torch.as_tensor(value).detach().cpu().numpy()
    return arrays, [dict(g) for g in optimizer["param_groups"]]


def _unflatten(tensors: dict[str, torch.Tensor], groups: list[dict[str, Any]]) -> Parameters:
    policy = {k.split("/", 1)[1]: v for k, v in tensors.items() if k.startswith("policy/")}
    state: dict[int, dict[str, torch.Tensor]] = {}
    for key, value in tensors.items():
        if key.startswith("optimizer/"):
            _, index, name = key.split("/", 2)
            state.setdefault(int(index), {})[name] = value
    for group in groups:
        if "betas" in group:
            group["betas"] = tuple(group["betas"])
    return {"policy": policy, "policy.optimizer": {"state": state, "param_groups": groups}}


__all__ = ["BUNDLED", "TopFile", "bundled_names", "read_top", "write_top"]
