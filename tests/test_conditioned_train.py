"""A conditioned top is an ordinary config: ``rein2 train`` trains it through the one loop, and
``rein2 generate`` reads its run directory."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import CONFIGS, meta_rows
from stable_baselines3 import PPO

from rein2_tiers import cli, generate
from rein2_tiers.config import parse_config
from rein2_tiers.errors import ConfigError
from rein2_tiers.hierarchy import build_graph
from rein2_tiers.inner.context import PROBE_SIZE
from rein2_tiers.transfer.build import load_transfer

PROBE = CONFIGS / "transfer" / "factory_conditioned_probe.yaml"


def tiny_conditioned(members: list[Any] | None = None) -> dict[str, Any]:
    """The probe top's config on three members, 36 meta-steps (3 rollouts of 4 x 3), checkpoints every 12."""
    data = yaml.safe_load(PROBE.read_text())
    meta = data["hierarchy"]["nodes"][0]
    meta["context"]["members"] = members or ["default", "reversed", {"obs_signs": [1, 1, -1, 1]}]
    meta["learner"]["kwargs"].update(batch_size=12, n_epochs=2)
    data["train"] = {"meta_steps": 36, "checkpoint_every": 12, "progress_bar": False}
    return data


def test_rein2_train_trains_a_conditioned_top_in_a_run_directory(tmp_path: Path, capsys) -> None:
    config = tmp_path / "top.yaml"
    config.write_text(yaml.safe_dump(tiny_conditioned()))
    assert cli.main(["train", str(config), "--out", str(tmp_path / "runs")]) == 0
    run = tmp_path / "runs" / "factory_conditioned_probe"
    made = {p.name for p in run.iterdir()}
    assert {"config.json", "result.json", "checkpoint", "models", "meta_steps"} <= made
    rows = meta_rows(run)
    assert [int(r["meta_step"]) for r in rows] == list(range(3, 37, 3))  # one row per step of the 3 tasks
    inner = [int(r["inner_steps"]) for r in rows]
    assert inner == sorted(inner) and inner[0] >= 3 * 10 * 8  # 3 tasks x 10 episodes, probes charged on top
    assert int(rows[0]["meta/inner_steps"]) - int(rows[0]["inner/inner_steps"]) > 0  # the probes
    top = PPO.load(run / "models" / "meta.zip", device="cpu")
    assert top.observation_space.shape == (PROBE_SIZE,) and top.num_timesteps == 36
    result = json.loads((run / "result.json").read_text())
    assert result["meta_steps"] == 36 and result["inner_steps"] == inner[-1]
    # the run directory is a TOP for rein2 generate
    out = tmp_path / "agent.zip"
    made = generate(run, {"force_sign": -1}, out=out, seed=1, budget=500)
    assert made.top == run.name and out.is_file() and made.inner_steps >= 10
    assert cli.main(["export-top", str(run), "-o", str(tmp_path / "exported")]) == 0  # and export-top's
    again = generate(tmp_path / "exported", {"force_sign": -1}, out=tmp_path / "b.zip", seed=1, budget=500)
    assert (again.how, again.inner_steps, again.score) == (made.how, made.inner_steps, made.score)
    zipped = generate(
        run / "models" / "meta.zip", {"force_sign": -1}, out=tmp_path / "c.zip", seed=1, budget=500
    )
    assert (zipped.how, zipped.inner_steps, zipped.score) == (made.how, made.inner_steps, made.score)


def test_the_converted_configs_are_run_configs_and_transfer_views() -> None:
    for path in sorted((CONFIGS / "transfer").glob("*.yaml")):
        view = load_transfer(path)
        assert view.context in ("probe", "descriptor", "probe_equivariant") and len(view.members) >= 11
        assert all(n.context is None for n in view.run.hierarchy.nodes)  # the template has no context


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (lambda d: d["hierarchy"]["nodes"][0]["context"].update(members=["nope"]), "unknown member 'nope'"),
        (lambda d: d["hierarchy"]["nodes"][0]["context"].update(members=[{"mass": 1}]), "mass"),
        (lambda d: d["hierarchy"]["nodes"][1].update(env={"id": "CartPole-v1"}), "no task family"),
        (lambda d: d["train"].update(n_envs=2), "n_envs must be 1"),
        (lambda d: d["hierarchy"]["nodes"][0]["context"].update(mode="psychic"), "mode"),
    ],
)
def test_a_bad_context_is_one_config_error(edit: Any, needle: str) -> None:
    data = tiny_conditioned()
    edit(data)
    with pytest.raises(ConfigError, match=needle):
        build_graph(parse_config(data))


def test_transfer_study_trains_its_top_through_rein2_train(tmp_path: Path) -> None:
    from rein2_tiers.experiments.tops import TopsArgs, run_tops

    run_tops(TopsArgs(config=PROBE, seeds=[0], meta_steps=22, variant="probe", out=tmp_path))
    out = tmp_path / "probe"
    record = json.loads((out / "seed0.json").read_text())
    rows = meta_rows_of(out / "seed0.csv")
    assert [int(r["meta_step"]) for r in rows] == [11, 22] and int(rows[-1]["inner_steps"]) == record[
        "pretrain_inner_steps"
    ]
    assert record["meta_steps"] == 22 and record["held_out_n"] == 8 and len(record["members"]) == 19
    top = PPO.load(out / "models" / "seed0.zip", device="cpu")
    assert top.num_timesteps == 22 and top.observation_space.shape == (PROBE_SIZE,)


def meta_rows_of(path: Path) -> list[dict[str, str]]:
    import csv

    with path.open(newline="") as f:
        return list(csv.DictReader(f))
