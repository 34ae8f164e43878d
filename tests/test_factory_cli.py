"""The factory from the command line: validation errors name the YAML path, graph, validate's cost table."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml
from factory_helpers import CONFIGS, factory_of, node

from rein2_tiers import cli


# -- validation errors name the YAML path -----------------------------------------------
def three_tier_yaml(edges: list[dict[str, str]]) -> dict[str, Any]:
    return {
        "hierarchy": {
            "nodes": [
                node("top", "ppo"),
                node("mid", "a2c"),
                node("other", "ppo"),
                node("leaf", "dqn", "CartPole-v1"),
            ],
            "edges": edges,
        },
        "evaluation": {"backend": "serial"},
    }


@pytest.mark.parametrize(
    ("edges", "path", "words"),
    [
        (
            [
                {"parent": "top", "child": "mid"},
                {"parent": "mid", "child": "leaf"},
                {"parent": "mid", "child": "other"},
                {"parent": "other", "child": "top"},
            ],
            "hierarchy.edges[3]",
            "cycle: top -> mid -> other -> top",
        ),
        (
            [
                {"parent": "top", "child": "mid"},
                {"parent": "other", "child": "mid"},
                {"parent": "mid", "child": "leaf"},
            ],
            "hierarchy.edges[1].child",
            "already has parent 'top'",
        ),
    ],
    ids=["cycle", "second-parent"],
)
def test_validate_names_the_yaml_path(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], edges: list[dict[str, str]], path: str, words: str
) -> None:
    config = tmp_path / "bad.yaml"
    config.write_text(yaml.safe_dump(three_tier_yaml(edges)))
    assert cli.main(["validate", str(config)]) == 2
    err = capsys.readouterr().err
    assert f"error: {path}: " in err and words in err


def test_an_algorithm_that_cannot_write_weights_is_a_config_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    nodes = [node("top", "ppo"), node("mid", "dqn"), node("leaf", "dqn", "CartPole-v1")]
    edges = [{"parent": "top", "child": "mid"}, {"parent": "mid", "child": "leaf"}]
    data = {"hierarchy": {"nodes": nodes, "edges": edges}, "evaluation": {"backend": "serial"}}
    config = tmp_path / "dqn_middle.yaml"
    config.write_text(yaml.safe_dump(data))
    assert cli.main(["validate", str(config)]) == 2
    err = capsys.readouterr().err
    assert "error: hierarchy.nodes[1].learner.algo: dqn cannot act in its outer env" in err


# -- the CLI: graph and validate's cost table --------------------------------------------
@pytest.mark.slow
def test_cli_graph_dot_and_png(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import matplotlib.image

    config = str(CONFIGS / "tiny_three_tier.yaml")
    assert cli.main(["graph", config, "-o", str(tmp_path / "g.dot")]) == 0
    dot = (tmp_path / "g.dot").read_text()
    assert dot.startswith("digraph rein2 {")
    for u, v in (("top", "mid_ppo"), ("top", "mid_a2c"), ("top", "mid_frozen"), ("mid_ppo", "cart_a")):
        assert f'"{u}" -> "{v}"' in dot
    assert "fixed" in dot and "random: 4" in dot
    assert cli.main(["graph", config, "-o", str(tmp_path / "g.png")]) == 0
    image = matplotlib.image.imread(tmp_path / "g.png")
    assert image.shape[0] > 300 and image.shape[1] > 300
    assert "wrote" in capsys.readouterr().out


def test_cli_validate_prints_the_cost_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["validate", str(CONFIGS / "tiny_three_tier.yaml")]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines()[2:9]}
    assert set(rows) == {"top", "mid_ppo", "mid_a2c", "mid_frozen", "cart_a", "cart_b", "cart_c"}
    # columns: node tier role algo env weights written controls steps/meta-step if-nested
    assert rows["top"][2:4] == ["agent", "ppo"]
    assert rows["mid_frozen"][2] == "fixed"
    assert rows["top"][7] == "12"  # controls: 3 middle nodes x size 4
    assert rows["mid_ppo"][6:8] == ["4", "6"]  # written by top, writes 5 % of its 114-weight DQN
    assert rows["top"][8] == "3,000"  # 3 leaves x N = 2 episodes x 500 steps
    assert rows["mid_a2c"][8] == "1,000" and rows["cart_a"][8] == "1,000"
    assert "one meta-step costs at most 3,000 inner-env steps" in out


@pytest.mark.slow
def test_example_builds_a_valid_three_tier_factory(tmp_path: Path) -> None:
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "examples" / "three_tier_factory.py"
    spec = importlib.util.spec_from_file_location("three_tier_example", path)
    assert spec is not None and spec.loader is not None
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    cfg = example.build_config(8, "serial", 0, str(tmp_path))
    env = factory_of(cfg)
    assert env.possible_agents == ["cartpole_meta", "acrobot_meta", "mountaincar_meta", "top"]
    assert {n.learner.algo for n in cfg.hierarchy.nodes} == {"ppo", "a2c", "dqn"}
