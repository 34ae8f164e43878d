"""Configs: every bundled file validates; every kind of bad input is one line naming its path."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from conftest import CONFIGS, tiny_dict

from rein2_tiers import cli
from rein2_tiers.config import load_config, parse_config
from rein2_tiers.errors import ConfigError
from rein2_tiers.hierarchy import build_graph
from rein2_tiers.wiring import build_system


@pytest.mark.parametrize("path", sorted(CONFIGS.glob("*.yaml")), ids=lambda p: p.name)
def test_bundled_configs_validate(path: Path) -> None:
    graph = build_graph(load_config(path))
    assert graph.number_of_nodes() >= 2


def test_paper_settings_are_bundled() -> None:
    for env in ("cartpole", "acrobot", "mountaincar"):
        for algo in ("ppo", "a2c"):
            cfg = load_config(CONFIGS / f"{env}_{algo}_dqn.yaml")
            meta, inner = cfg.hierarchy.nodes
            assert meta.learner.algo == algo and inner.learner.algo == "dqn"
            assert cfg.hierarchy.edges[0].strategy.fraction == 0.01
            assert cfg.evaluation.episodes == 10


def _mutated(change) -> dict:
    data = copy.deepcopy(tiny_dict())
    change(data)
    return data


BAD = {
    "unknown key": (lambda d: d["evaluation"].update(bogus=1), "evaluation.bogus", "unknown key"),
    "yaml float string": (
        lambda d: d["hierarchy"]["nodes"][0]["learner"]["kwargs"].update(learning_rate="1e-3"),
        "hierarchy.nodes[0].learner.kwargs.learning_rate",
        "1.0e-3",
    ),
    "wrong type": (lambda d: d["evaluation"].update(episodes="ten"), "evaluation.episodes", "integer"),
    "unknown algo": (
        lambda d: d["hierarchy"]["nodes"][0]["learner"].update(algo="ppo2"),
        "hierarchy.nodes[0].learner.algo",
        "unknown algorithm 'ppo2'",
    ),
    "unknown env": (
        lambda d: d["hierarchy"]["nodes"][1].update(env="CartPole-v9"),
        "hierarchy.nodes[1].env.id",
        "CartPole-v9",
    ),
    "unknown strategy": (
        lambda d: d["hierarchy"]["edges"][0]["strategy"].update(name="magic"),
        "hierarchy.edges[0].strategy.name",
        "unknown strategy 'magic'",
    ),
    "fraction above 1": (
        lambda d: d["hierarchy"]["edges"][0]["strategy"].update(fraction=1.5),
        "hierarchy.edges[0].strategy.fraction",
        "less than or equal to 1",
    ),
    "fraction zero": (
        lambda d: d["hierarchy"]["edges"][0]["strategy"].update(fraction=0.0),
        "hierarchy.edges[0].strategy.fraction",
        "greater than 0",
    ),
    "leaf without env": (
        lambda d: d["hierarchy"]["nodes"][1].pop("env"),
        "hierarchy.nodes[1].env",
        "needs an env",
    ),
    "non-leaf with env": (
        lambda d: d["hierarchy"]["nodes"][0].update(env="CartPole-v1"),
        "hierarchy.nodes[0].env",
        "cannot have an env",
    ),
    "cycle": (
        lambda d: d["hierarchy"]["edges"].append({"parent": "inner", "child": "meta"}),
        "hierarchy.edges[1]",
        "cycle",
    ),
    "two parents": (
        lambda d: (
            d["hierarchy"]["nodes"].append({"id": "meta2", "learner": {"algo": "a2c"}}),
            d["hierarchy"]["edges"].append({"parent": "meta2", "child": "inner"}),
        ),
        "hierarchy.edges[1].child",
        "already has parent 'meta'",
    ),
    "unknown edge node": (
        lambda d: d["hierarchy"]["edges"][0].update(child="ghost"),
        "hierarchy.edges[0].child",
        "unknown node 'ghost'",
    ),
    "infinite action bound": (
        lambda d: d["hierarchy"]["nodes"][0]["outer"].update(action_bound=float("inf")),
        "hierarchy.nodes[0].outer.action_bound",
        "finite number",
    ),
    "unknown backend": (
        lambda d: d["evaluation"].update(backend="gpu"),
        "evaluation.backend",
        "unknown backend",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_config_names_the_path(case: str) -> None:
    change, path, text = BAD[case]
    with pytest.raises(ConfigError) as err:
        build_graph(parse_config(_mutated(change)))
    assert err.value.path == path
    assert text in str(err.value)


@pytest.mark.slow
def test_subset_larger_than_child_is_rejected() -> None:
    cfg = parse_config(
        _mutated(lambda d: d["hierarchy"]["edges"][0]["strategy"].update(size=10**6, fraction=None))
    )
    with pytest.raises(ConfigError, match=r"hierarchy.edges\[0\].strategy.size: size 1000000 exceeds"):
        build_system(cfg)


def test_cli_validate_bad_yaml_is_one_line_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("seed: 0\nhierarchy: [unclosed\n")
    assert cli.main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "broken YAML" in err and "Traceback" not in err


def test_cli_validate_reports_path(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = (CONFIGS / "tiny_two_tier.yaml").read_text().replace("algo: ppo", "algo: ppo3")
    path = tmp_path / "c.yaml"
    path.write_text(text)
    assert cli.main(["validate", str(path)]) == 2
    assert "hierarchy.nodes[0].learner.algo: unknown algorithm 'ppo3'" in capsys.readouterr().err


def test_cli_validate_prints_the_hierarchy(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["validate", str(CONFIGS / "cartpole_ppo_dqn.yaml")]) == 0
    out = capsys.readouterr().out
    assert "config OK" in out and "4,610" in out and "46" in out  # DQN [64, 64] on CartPole, RBV 1 %


def test_missing_file_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="cannot read config"):
        load_config("does/not/exist.yaml")


def test_cli_output_into_a_closed_pipe_is_quiet(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """`rein2 validate x.yaml | head -1`: no traceback when the reader leaves early."""
    import os

    read, write = os.pipe()
    os.close(read)  # the reader has gone: every write is EPIPE
    with capsys.disabled(), open(write, "w", buffering=1) as closed:
        monkeypatch.setattr("sys.stdout", closed)
        assert cli.main(["validate", str(CONFIGS / "cartpole_ppo_dqn.yaml")]) == 0
        monkeypatch.undo()
