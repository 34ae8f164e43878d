"""``rein2 plot``: curves of run directories and study trial CSVs; one-line errors."""

from __future__ import annotations

import ast
import json
from pathlib import Path
from typing import Any

import pytest
from conftest import ROOT

from rein2_tiers.cli import main
from rein2_tiers.config import RunConfig
from rein2_tiers.errors import ConfigError
from rein2_tiers.plot import figure, load_curves, plot
from rein2_tiers.run import train

TRIAL_CSV = "meta_step,inner_steps,score,best,reward\n1,20,9,9.5,9\n2,45,12,12,12\n4,90,30,25,30\n"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from conftest import tiny_dict

    from rein2_tiers.config import parse_config

    cfg: RunConfig = parse_config(tiny_dict())
    return train(cfg, out_dir=tmp_path_factory.mktemp("runs")).run_dir


def test_plot_run_and_trials(run_dir: Path, tmp_path: Path) -> None:
    for seed in (0, 1):
        (tmp_path / f"tiny-base-s{seed}.csv").write_text(TRIAL_CSV)
    (tmp_path / "base.csv").write_text("algo,seed,env_steps,score\nppo,0,10,20\nppo,0,100,200\n")
    curves = load_curves(run_dir)
    assert len(curves) == 1 and curves[0].env_id == "CartPole-v1" and curves[0].meta_steps[-1] == 16
    assert {c.group for c in load_curves(tmp_path / "tiny-base-s1.csv")} == {"tiny-base"}
    out = tmp_path / "curves.png"
    trials = [tmp_path / "tiny-base-s0.csv", tmp_path / "tiny-base-s1.csv"]
    extra = ["--paper", "CartPole-v1/PPO", "--baseline", str(tmp_path / "base.csv")]
    code = main(["plot", str(run_dir), *map(str, trials), "-o", str(out), *extra])
    assert code == 0 and out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "tiny-base-s0.json").write_text('{"label": "tiny", "variant": "base"}')
    assert plot([tmp_path], tmp_path / "study.svg").stat().st_size > 0  # a study folder: its trials


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["{tmp}/nope", "-o", "{tmp}/x.png"], "no such run directory or file"),
        (["{tmp}", "-o", "{tmp}/x.png"], "no meta_steps/progress.csv"),
        (["{tmp}/x.yaml", "-o", "{tmp}/x.png"], "unknown input '.yaml'"),
        (["{tmp}/empty.csv", "-o", "{tmp}/x.png"], "no rows"),
        (["{run}", "-o", "{tmp}/x.gif"], "unknown output format '.gif'"),
        (["{run}", "-o", "{tmp}/x.png", "--paper", "Pong/PPO"], "unknown cell 'Pong/PPO'"),
        (["{run}", "-o", "{tmp}/x.png", "--baseline", "{tmp}/x.yaml"], "not a .csv file"),
    ],
)
def test_plot_errors_are_one_line(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], match: str
) -> None:
    (tmp_path / "x.yaml").write_text("a: 1\n")
    (tmp_path / "empty.csv").write_text("meta_step,score\n")
    argv = [a.format(tmp=tmp_path, run=run_dir) for a in args]
    assert main(["plot", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rein2 plot: error: ") and match in err and err.count("\n") == 1


def test_plot_api_raises_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such run directory"):
        plot([tmp_path / "nope"], tmp_path / "x.png")


def test_plot_module_imports_neither_torch_nor_sb3() -> None:
    tree = ast.parse((ROOT / "rein2_tiers" / "plot.py").read_text())
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not {n for n in names if n.split(".")[0] in ("torch", "stable_baselines3")}


FACTORY_CSV = (
    "meta_step,inner_steps,a/score,a/best,a/inner_steps,b/score,b/best,b/inner_steps\n"
    "1,30,9,9,10,20,20,20\n2,80,12,12,30,30,30,50\n"
)


def test_factory_leaves_use_their_own_inner_steps_and_can_be_chosen(tmp_path: Path) -> None:
    csv = tmp_path / "f.csv"
    csv.write_text(FACTORY_CSV)
    curves = {c.leaf: c for c in load_curves(csv)}
    assert list(curves["a"].inner_steps) == [10, 30]  # the leaf's own steps, not the run's 30 / 80
    assert list(curves["b"].inner_steps) == [20, 50]
    assert plot([csv], tmp_path / "a.png", leaves=["a"]).is_file()
    with pytest.raises(ConfigError, match="no input has a leaf named c"):
        plot([csv], tmp_path / "c.png", leaves=["c"])


def _trial(path: Path, steps: int, score: float, env: str = "CartPole-v1") -> Path:
    rows = "".join(f"{t},{20 * t},{score},{score},{score}\n" for t in range(1, steps + 1))
    path.write_text("meta_step,inner_steps,score,best,reward\n" + rows)
    path.with_suffix(".json").write_text(
        json.dumps({"label": "tiny", "variant": "base", "leaves": {"inner": {"env_id": env}}})
    )
    return path


def _solid(ax: Any) -> Any:
    return next(line for line in ax.get_lines() if line.get_linestyle() == "-")


def test_the_mean_over_seeds_stops_where_the_shortest_seed_ends(tmp_path: Path) -> None:
    """Seeds of 100 and 60 meta-steps scoring 100 and 0: the mean is 50 where both have data and
    is not drawn past 60 (a mean of the remaining seed would jump to 100); a tick marks the end."""
    trials = [
        _trial(tmp_path / "tiny-base-s0.csv", 100, 100.0),
        _trial(tmp_path / "tiny-base-s1.csv", 60, 0.0),
    ]
    fig = figure(trials, smooth=1)
    for ax in fig.axes:
        mean = _solid(ax)
        assert max(mean.get_ydata()) == pytest.approx(50.0) == min(mean.get_ydata())
        assert max(mean.get_xdata()) <= (60 if ax is fig.axes[0] else 1200)
        assert any(line.get_marker() == "|" for line in ax.get_lines())
    assert fig.get_suptitle().startswith("band: min-max over seeds, mean and band where every seed")


def test_paper_cells_past_a_short_run_are_named_not_drawn(tmp_path: Path) -> None:
    trial = _trial(tmp_path / "tiny-base-s0.csv", 100, 20.0)
    fig = figure([trial], paper=["CartPole-v1/PPO"])
    ax = fig.axes[0]
    assert ax.get_xlim()[1] < 200  # not stretched to the paper's 2 500
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "paper REIN-2 (PPO + DQN), CartPole-v1 (beyond this run: @ 1000, 2500)" in labels
    assert "band" not in fig.get_suptitle()  # one seed: no band to speak of


def test_solve_thresholds_are_labelled_on_a_factory_log(tmp_path: Path) -> None:
    log = tmp_path / "f.csv"
    log.write_text("meta_step,inner_steps,a/score,a/inner_steps,b/score,b/inner_steps\n1,30,9,10,-500,20\n")
    log.with_suffix(".json").write_text(
        json.dumps({"leaves": {"a": {"env_id": "CartPole-v1"}, "b": {"env_id": "Acrobot-v1"}}})
    )
    fig = figure([log])
    for ax in fig.axes:
        texts = {t.get_text() for t in ax.texts}
        assert {"solved: 475 (CartPole-v1)", "solved: -100 (Acrobot-v1)"} <= texts
    assert fig.get_suptitle() == "dotted: solve threshold"


def test_graph_title_is_not_clipped(tmp_path: Path) -> None:
    import matplotlib.image

    out = tmp_path / "h.png"
    assert main(["graph", str(ROOT / "configs" / "tiny_two_tier.yaml"), "-o", str(out)]) == 0
    image = matplotlib.image.imread(out)[..., :3]
    assert image[:, 0].min() > 0.99 and image[:, -1].min() > 0.99  # white at both edges: nothing cut
    assert image[: image.shape[0] // 8].min() < 0.5  # the title is there, near the top
