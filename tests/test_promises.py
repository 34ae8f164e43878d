"""Promises the docs make that no other test held: seeds by name, TensorBoard on resume, size vs fraction.

- ``seed_name``: a node seeded by another name starts with that name's weights and subset;
- ``derived_seed``: adding a node (a sibling leaf, a second tree) changes no other node's seed;
- a resumed run purges the TensorBoard events the killed run wrote after its checkpoint;
- a strategy's ``size`` overrides the default ``fraction`` and is refused beside another one.
"""

from __future__ import annotations

import copy
import json
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import ROOT, tiny_dict

from rein2_tiers.config import parse_config
from rein2_tiers.errors import ConfigError
from rein2_tiers.run import train
from rein2_tiers.wiring import build_system


def _initial(data: dict[str, Any]) -> tuple[dict[str, np.ndarray], dict[tuple[str, str], np.ndarray]]:
    """Every node's initial weights and every edge's subset indices of the system ``data`` builds."""
    system = build_system(parse_config(data))
    try:
        weights = {n: learner.get_flat().copy() for n, learner in system.learners.items()}
        subsets = {edge: s.indices.copy() for edge, s in system.subsets.items()}
    finally:
        system.close()
    return weights, subsets


def _rename(data: dict[str, Any], old: str, new: str) -> None:
    for node in data["hierarchy"]["nodes"]:
        if node["id"] == old:
            node["id"] = new
    for edge in data["hierarchy"]["edges"]:
        for end in ("parent", "child"):
            if edge[end] == old:
                edge[end] = new


def test_seed_name_makes_a_renamed_node_start_as_the_name_it_gives() -> None:
    weights, subsets = _initial(tiny_dict())
    renamed = tiny_dict()
    _rename(renamed, "inner", "leaf")
    other_w, other_s = _initial(renamed)
    assert not np.array_equal(other_w["leaf"], weights["inner"])  # a new id: new weights ...
    assert not np.array_equal(other_s[("meta", "leaf")], subsets[("meta", "inner")])  # ... and subset
    renamed["hierarchy"]["nodes"][1]["seed_name"] = "inner"
    named_w, named_s = _initial(renamed)
    np.testing.assert_array_equal(named_w["leaf"], weights["inner"])
    np.testing.assert_array_equal(named_s[("meta", "leaf")], subsets[("meta", "inner")])
    np.testing.assert_array_equal(named_w["meta"], weights["meta"])


def test_adding_a_node_changes_no_other_seed() -> None:
    weights, subsets = _initial(tiny_dict())
    data = tiny_dict()
    nodes, edges = data["hierarchy"]["nodes"], data["hierarchy"]["edges"]
    sibling = {**copy.deepcopy(nodes[1]), "id": "inner2"}  # a second leaf under meta
    second_root = {**copy.deepcopy(nodes[0]), "id": "meta_b"}  # and a second tree beside it
    second_leaf = {**copy.deepcopy(nodes[1]), "id": "inner_b"}
    nodes += [sibling, second_root, second_leaf]
    edges += [
        {**copy.deepcopy(edges[0]), "child": "inner2"},
        {**copy.deepcopy(edges[0]), "parent": "meta_b", "child": "inner_b"},
    ]
    grown_w, grown_s = _initial(data)
    np.testing.assert_array_equal(grown_w["inner"], weights["inner"])
    np.testing.assert_array_equal(grown_s[("meta", "inner")], subsets[("meta", "inner")])
    assert not np.array_equal(grown_w["inner2"], grown_w["inner"])  # the new nodes have their own seeds
    assert grown_w["meta_b"].shape == weights["meta"].shape
    assert not np.array_equal(grown_w["meta_b"], weights["meta"])


# Train, flush every TensorBoard writer a few env steps after the checkpoint of meta-step 8, SIGKILL.
KILLER = """
import gc, json, os, signal, sys
from pathlib import Path
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger
from rein2_tiers.config import parse_config
from rein2_tiers.run import train
from rein2_tiers.training.recorder import flush_tensorboard

data, out = json.loads(sys.argv[1]), Path(sys.argv[2])
state = out / data["name"] / "checkpoint" / "state.json"

class Kill(BaseCallback):
    seen = 0
    def _on_step(self):
        if state.exists() and json.loads(state.read_text())["meta_steps"] >= 8:
            Kill.seen += 1
            if Kill.seen == 6:
                flush_tensorboard([o for o in gc.get_objects() if isinstance(o, Logger)])
                os.kill(os.getpid(), signal.SIGKILL)
        return True

train(parse_config(data), out_dir=out, callbacks={"meta": Kill()})
"""


def _events(folder: Path) -> list[tuple[str, int, float] | tuple[str, int]]:
    """The raw events of a folder's event files in write order: (tag, step, value) and ("START", step)."""
    from tensorboard.backend.event_processing.event_file_loader import EventFileLoader
    from tensorboard.util.tensor_util import make_ndarray

    out: list[Any] = []
    for path in sorted(folder.glob("events.out.tfevents.*")):  # name order, as TensorBoard reads them
        for event in EventFileLoader(str(path)).Load():
            if event.HasField("session_log") and event.session_log.status == event.session_log.START:
                out.append(("START", event.step))
            out += [(v.tag, event.step, float(make_ndarray(v.tensor))) for v in event.summary.value]
    return out


def _as_read(events: list[Any]) -> list[tuple[str, int, float]]:
    """What TensorBoard shows: a START at step s purges the earlier events at steps >= s."""
    shown: list[tuple[str, int, float]] = []
    for event in events:
        if event[0] == "START":
            shown = [e for e in shown if e[1] < event[1]]
        else:
            shown.append(event)
    return shown


@pytest.mark.slow
def test_a_resumed_run_purges_the_tensorboard_events_after_its_checkpoint(tmp_path: Path) -> None:
    data = tiny_dict()
    data["train"].update(meta_steps=24, checkpoint_every=8, log_formats=["csv", "tensorboard"])
    whole = train(parse_config(data), out_dir=tmp_path / "a").run_dir
    proc = subprocess.run(
        [sys.executable, "-c", KILLER, json.dumps(data), str(tmp_path / "b")],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    run = tmp_path / "b" / data["name"]
    saved = json.loads((run / "checkpoint" / "state.json").read_text())["meta_steps"]
    killed = _events(run / "meta_steps")
    assert max(e[1] for e in killed) > saved  # the killed run wrote events the checkpoint lacks
    train(parse_config(data), resume=run)
    events = _events(run / "meta_steps")
    assert ("START", saved + 1) in events  # the resumed writer's purge marker
    shown = _as_read(events)
    files = sorted(p.name for p in (run / "meta_steps").glob("events.out.tfevents.*"))
    assert len(shown) == len(set((tag, step) for tag, step, _ in shown)), (
        files,
        saved,
        [e for e in events if e[0] == "START"],
    )  # no step twice
    assert shown == _as_read(_events(whole / "meta_steps"))  # as if it had never stopped
    assert {tag for tag, _, value in shown if value > 0} >= {"inner/score", "inner_steps"}  # real values


def test_a_size_overrides_the_default_fraction_and_not_another() -> None:
    data = tiny_dict()
    data["hierarchy"]["edges"][0]["strategy"] = {"name": "random", "size": 7}
    _, subsets = _initial(data)
    assert subsets[("meta", "inner")].size == 7
    data["hierarchy"]["edges"][0]["strategy"]["fraction"] = 0.5
    with pytest.raises(ConfigError, match=r"strategy.*either fraction or size"):
        parse_config(data)
