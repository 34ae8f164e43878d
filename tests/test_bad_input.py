"""The bad-input table: everything a user can get wrong is one line, exit code 2, and touches nothing.

Each case builds its input in a fresh folder, runs the CLI in-process, and asserts the exit
code, that stderr is one line naming the culprit (no traceback), and that no file in the
watched folder (the run directory, ``--out`` or the agent's folder) changed.
"""

from __future__ import annotations

import copy
import hashlib
import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import tiny_dict

from rein2_tiers import cli
from rein2_tiers.config import load_config, parse_config
from rein2_tiers.run import train
from rein2_tiers.rundir import RunLock

READ_ONLY = Path("/sys/rein2-out")  # not creatable even by root


@dataclass
class Case:
    """argv (with ``{dir}``, ``{run}``, ``{cfg}``, ``{zip}`` filled in) and the text stderr must hold."""

    argv: list[str]
    expect: str
    prepare: Callable[[Path, Path], None] | None = None


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("finished")
    data = tiny_dict()
    data["train"].update(meta_steps=8, checkpoint_every=4)
    return train(parse_config(data), out_dir=out).run_dir


def _write_config(folder: Path, change: Callable[[dict[str, Any]], Any] | None = None) -> Path:
    data = copy.deepcopy(tiny_dict())
    data["train"].update(meta_steps=8, checkpoint_every=4)
    if change is not None:
        change(data)
    path = folder / "c.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _meta(d: dict[str, Any]) -> dict[str, Any]:
    node: dict[str, Any] = d["hierarchy"]["nodes"][0]
    return node


def _meta_kwargs(**kwargs: Any) -> Callable[[dict[str, Any]], Any]:
    return lambda d: _meta(d)["learner"]["kwargs"].update(kwargs)


def _leaf_kwargs(**kwargs: Any) -> Callable[[dict[str, Any]], Any]:
    return lambda d: d["hierarchy"]["nodes"][1]["learner"].setdefault("kwargs", {}).update(kwargs)


def _text(content: str | bytes) -> Callable[[Path, Path], None]:
    def prepare(folder: Path, run: Path) -> None:
        path = folder / "c.yaml"
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)

    return prepare


def _config(change: Callable[[dict[str, Any]], Any]) -> Callable[[Path, Path], None]:
    return lambda folder, run: _write_config(folder, change) and None


def _bomb() -> str:
    lines = ['a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for i in range(1, 9):
        lines.append(f"{chr(97 + i)}: &{chr(97 + i)} [" + ", ".join([f"*{chr(96 + i)}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def _state(edit: Callable[[dict[str, Any]], Any]) -> Callable[[Path, Path], None]:
    """Edit the run's checkpoint state.json and fix its hash in the manifest: valid manifest, bad content."""

    def prepare(folder: Path, run: Path) -> None:
        ckpt = run / "checkpoint"
        state = json.loads((ckpt / "state.json").read_text())
        result = edit(state)
        (ckpt / "state.json").write_text(json.dumps(result if isinstance(result, list) else state))
        _rehash(ckpt)

    return prepare


def _rehash(ckpt: Path) -> None:
    manifest = json.loads((ckpt / "manifest.json").read_text())
    for rel in manifest:
        manifest[rel] = hashlib.sha256((ckpt / rel).read_bytes()).hexdigest()
    (ckpt / "manifest.json").write_text(json.dumps(manifest))


def _checkpoint_file(rel: str, content: bytes, rehash: bool = True) -> Callable[[Path, Path], None]:
    def prepare(folder: Path, run: Path) -> None:
        (run / "checkpoint" / rel).write_bytes(content)
        if rehash and rel != "manifest.json":
            _rehash(run / "checkpoint")

    return prepare


def _lock(folder: Path, run: Path) -> None:
    _HELD.append(RunLock(run).acquire())  # a second open of the lock file conflicts, even in-process


def _no_checkpoint(folder: Path, run: Path) -> None:
    shutil.rmtree(run / "checkpoint")


def _file(name: str, content: bytes) -> Callable[[Path, Path], None]:
    def prepare(folder: Path, run: Path) -> None:
        (folder / name).write_bytes(content)
        _write_config(folder)

    return prepare


def _zip_without_data(folder: Path, run: Path) -> None:
    import zipfile

    with zipfile.ZipFile(folder / "agent.zip", "w") as z:
        z.writestr("hello.txt", "hi")


TRAIN = ["train", "{cfg}", "--out", "{dir}/out"]
RESUME = ["train", "{cfg}", "--resume", "{run}"]
EVAL = ["evaluate", "{zip}", "--env", "CartPole-v1", "--episodes", "2"]
N0 = "hierarchy.nodes[0].learner"
N1 = "hierarchy.nodes[1].learner"

CASES: dict[str, Case] = {
    # -- YAML ----------------------------------------------------------------------------
    "yaml broken": Case(["validate", "{cfg}"], "line 3, column 1: broken YAML", _text("a: [1,\nb: 2\n")),
    "yaml duplicate key": Case(
        ["validate", "{cfg}"],
        "line 4: duplicate key 'train' (first at line 2)",
        _text("seed: 0\ntrain: {meta_steps: 3}\nname: x\ntrain: {meta_steps: 5}\n"),
    ),
    "yaml duplicate nested key": Case(
        TRAIN,
        "line 2: duplicate key 'episodes' (first at line 1)",
        _text("evaluation: {episodes: 3,\n  episodes: 4}\n"),
    ),
    "yaml alias bomb": Case(
        ["validate", "{cfg}"], "YAML nodes (aliases expanded); at most 100,000", _text(_bomb())
    ),
    "yaml too many aliases": Case(
        ["validate", "{cfg}"],
        "YAML aliases; at most 100",
        _text("a: &a 1\nb: [" + ", ".join(["*a"] * 150) + "]\n"),
    ),
    "yaml not utf-8": Case(
        ["validate", "{cfg}"], "line 2: not UTF-8 text (byte 0xe9", _text(b"seed: 0\nname: caf\xe9\n")
    ),
    "yaml nested too deep": Case(
        ["validate", "{cfg}"], "nested", _text("a: " + "[" * 3000 + "]" * 3000 + "\n")
    ),
    "yaml not a mapping": Case(
        ["validate", "{cfg}"], "the config must be a mapping, got list", _text("- 1\n- 2\n")
    ),
    "yaml python tag": Case(
        ["validate", "{cfg}"],
        "broken YAML: could not determine a constructor",
        _text("a: !!python/object:os.system x\n"),
    ),
    "config missing": Case(["validate", "{dir}/nope.yaml"], "cannot read config", None),
    "config is a folder": Case(["validate", "{dir}"], "cannot read config", None),
    "float string 1e-3": Case(
        TRAIN, "learning_rate: got the string '1e-3'", _config(_meta_kwargs(learning_rate="1e-3"))
    ),
    "unknown key": Case(
        TRAIN, "evaluation.bogus: unknown key", _config(lambda d: d["evaluation"].update(bogus=1))
    ),
    "seed negative in yaml": Case(
        TRAIN, "seed: Input should be greater than or equal to 0", _config(lambda d: d.update(seed=-1))
    ),
    # -- learner settings pydantic accepts but SB3/torch refuse -----------------------------
    "net_arch negative": Case(
        TRAIN,
        f"{N1}.net_arch[0]: Input should be greater",
        _config(lambda d: d["hierarchy"]["nodes"][1]["learner"].update(net_arch=[-3])),
    ),
    "net_arch zero": Case(
        ["validate", "{cfg}"],
        f"{N0}.net_arch[0]: Input should be greater",
        _config(lambda d: _meta(d)["learner"].update(net_arch=[0])),
    ),
    "learning_rate negative": Case(
        ["validate", "{cfg}"],
        f"{N0}.kwargs.learning_rate: must be > 0, got -0.001",
        _config(_meta_kwargs(learning_rate=-0.001)),
    ),
    "learning_rate zero": Case(
        TRAIN, f"{N0}.kwargs.learning_rate: must be > 0", _config(_meta_kwargs(learning_rate=0.0))
    ),
    "learning_rate nan": Case(
        TRAIN,
        f"{N0}.kwargs.learning_rate: must be a finite number",
        _config(_meta_kwargs(learning_rate=float("nan"))),
    ),
    "gamma above 1": Case(
        TRAIN, f"{N0}.kwargs.gamma: must be <= 1, got 1.5", _config(_meta_kwargs(gamma=1.5))
    ),
    "n_steps zero": Case(
        TRAIN, f"{N0}.kwargs.n_steps: must be an integer >= 1, got 0", _config(_meta_kwargs(n_steps=0))
    ),
    "batch_size zero": Case(
        TRAIN, f"{N0}.kwargs.batch_size: must be an integer >= 1", _config(_meta_kwargs(batch_size=0))
    ),
    "batch_size one (SB3 assert)": Case(
        TRAIN,
        f"{N0}: PPO refuses these settings: `batch_size` must be greater than 1",
        _config(_meta_kwargs(batch_size=1)),
    ),
    "n_epochs a string": Case(
        TRAIN, f"{N0}.kwargs.n_epochs: must be an integer, got 'ten'", _config(_meta_kwargs(n_epochs="ten"))
    ),
    "unknown SB3 keyword": Case(
        ["validate", "{cfg}"],
        f"{N0}.kwargs.bogus_kw: PPO takes no argument 'bogus_kw'",
        _config(_meta_kwargs(bogus_kw=3)),
    ),
    "A2C keyword on PPO": Case(
        TRAIN, f"{N0}.kwargs.use_rms_prop: PPO takes no argument", _config(_meta_kwargs(use_rms_prop=True))
    ),
    "reserved seed keyword": Case(
        TRAIN, f"{N0}.kwargs.seed: rein2_tiers sets 'seed' itself", _config(_meta_kwargs(seed=3))
    ),
    "unknown policy": Case(
        TRAIN,
        f"{N0}.policy: PPO has no policy 'MlpPolicyy'",
        _config(lambda d: _meta(d)["learner"].update(policy="MlpPolicyy")),
    ),
    "policy_kwargs unknown": Case(
        TRAIN,
        f"{N0}.kwargs.policy_kwargs.wings: ActorCriticPolicy takes no argument",
        _config(_meta_kwargs(policy_kwargs={"wings": 2})),
    ),
    "policy_kwargs activation string": Case(
        TRAIN,
        f"{N0}.kwargs.policy_kwargs.activation_fn: takes a Python class",
        _config(_meta_kwargs(policy_kwargs={"activation_fn": "Tanh"})),
    ),
    "policy_kwargs net_arch twice": Case(
        TRAIN,
        f"{N0}.kwargs.policy_kwargs.net_arch: give net_arch once",
        _config(_meta_kwargs(policy_kwargs={"net_arch": [8]})),
    ),
    "dqn exploration_fraction": Case(
        TRAIN,
        f"{N1}.kwargs.exploration_fraction: must be <= 1",
        _config(_leaf_kwargs(exploration_fraction=2.0)),
    ),
    "dqn train_freq": Case(
        TRAIN,
        f"{N1}.kwargs.train_freq: must be an integer >= 1 or [n, 'step' | 'episode']",
        _config(_leaf_kwargs(train_freq=[4, "week"])),
    ),
    "dqn as meta-learner": Case(
        TRAIN,
        f"{N0}.algo: dqn cannot act in its outer env",
        _config(lambda d: _meta(d)["learner"].update(algo="dqn", kwargs={})),
    ),
    "sac leaf on CartPole": Case(
        TRAIN,
        f"{N1}.algo: sac cannot act in the env 'CartPole-v1'",
        _config(lambda d: d["hierarchy"]["nodes"][1]["learner"].update(algo="sac")),
    ),
    "unknown backend": Case(
        ["train", "{cfg}", "--out", "{dir}/out", "--backend", "gpu"],
        "evaluation.backend: unknown backend 'gpu'",
        _config(lambda d: None),
    ),
    "env kwargs unknown": Case(
        TRAIN,
        "hierarchy.nodes[1].env.kwargs: gymnasium cannot make 'CartPole-v1': CartPoleEnv.__init__() got an",
        _config(
            lambda d: d["hierarchy"]["nodes"][1].update(env={"id": "CartPole-v1", "kwargs": {"bogus": 1}})
        ),
    ),
    "env max_episode_steps negative": Case(
        ["validate", "{cfg}"],
        "hierarchy.nodes[1].env.kwargs: gymnasium cannot make 'CartPole-v1': Expect the `max_episode_steps`",
        _config(
            lambda d: d["hierarchy"]["nodes"][1].update(
                env={"id": "CartPole-v1", "kwargs": {"max_episode_steps": -5}}
            )
        ),
    ),
    # -- CLI arguments -------------------------------------------------------------------
    "train --seed -5": Case(
        [*TRAIN, "--seed", "-5"],
        "argument --seed: expected an integer >= 0, got -5",
        _config(lambda d: None),
    ),
    "train --seed abc": Case(
        [*TRAIN, "--seed", "abc"], "argument --seed: expected an integer, got 'abc'", _config(lambda d: None)
    ),
    "train --out with --resume": Case(
        [*TRAIN, "--resume", "{run}"], "argument --resume: not allowed with argument --out", None
    ),
    "evaluate --seed -1": Case(
        [*EVAL, "--seed", "-1"], "argument --seed: expected an integer >= 0, got -1", None
    ),
    "run name with a slash": Case(
        TRAIN, "is not a folder name", _config(lambda d: d.update(name="../../elsewhere"))
    ),
    "run name ..": Case(TRAIN, "is not a folder name", _config(lambda d: d.update(name=".."))),
    "train --meta-steps 0": Case(
        [*TRAIN, "--meta-steps", "0"],
        "argument --meta-steps: expected an integer >= 1, got 0",
        _config(lambda d: None),
    ),
    "train --meta-steps -1": Case(
        [*TRAIN, "--meta-steps", "-1"],
        "argument --meta-steps: expected an integer >= 1, got -1",
        _config(lambda d: None),
    ),
    "train unknown option": Case(
        [*TRAIN, "--metasteps", "3"], "unrecognized arguments: --metasteps 3", _config(lambda d: None)
    ),
    "train --out is a file": Case(
        ["train", "{cfg}", "--out", "{dir}/afile"], "--out: '", _file("afile", b"x")
    ),
    "train --out under a file": Case(
        ["train", "{cfg}", "--out", "{dir}/afile/sub"], "is a file, not a folder", _file("afile", b"x")
    ),
    "train --out read-only": Case(
        ["train", "{cfg}", "--out", str(READ_ONLY)],
        f"--out: cannot create folder '{READ_ONLY}'",
        _config(lambda d: None),
    ),
    "train --resume missing": Case(
        ["train", "{cfg}", "--resume", "{dir}/nope"], "--resume: no run directory at", _config(lambda d: None)
    ),
    "evaluate --episodes 0": Case(
        [*EVAL[:-1], "0"], "argument --episodes: expected an integer >= 1, got 0", None
    ),
    "evaluate --env unknown": Case(
        ["evaluate", "{zip}", "--env", "NoSuchEnv-v0"], "env: unknown gymnasium env 'NoSuchEnv-v0'", None
    ),
    "evaluate --env missing": Case(
        ["evaluate", "{zip}"], "the following arguments are required: --env", None
    ),
    "evaluate missing zip": Case(
        ["evaluate", "{dir}/nope.zip", "--env", "CartPole-v1"], "no prepared agent at", None
    ),
    "evaluate not a zip": Case(
        ["evaluate", "{dir}/agent.zip", "--env", "CartPole-v1"],
        "is not an SB3 model zip (not a zip file)",
        _file("agent.zip", b"not a zip"),
    ),
    "evaluate zip without data": Case(
        ["evaluate", "{dir}/agent.zip", "--env", "CartPole-v1"],
        "is not an SB3 model zip (it has no data",
        _zip_without_data,
    ),
    "evaluate wrong --algo": Case([*EVAL, "--algo", "ppo"], "holds a DQN agent, not ppo (--algo)", None),
    "evaluate unknown --algo": Case([*EVAL, "--algo", "ppo9"], "unknown algorithm 'ppo9' (--algo)", None),
    "evaluate on another env": Case(
        ["evaluate", "{zip}", "--env", "Acrobot-v1"],
        "expects an observation space of shape (4,); Acrobot-v1 has",
        None,
    ),
    "graph -o out.xyz": Case(
        ["graph", "{cfg}", "-o", "{dir}/out.xyz"], "argument -o/--output: '", _config(lambda d: None)
    ),
    "graph -o missing folder": Case(
        ["graph", "{cfg}", "-o", "{dir}/no/such/out.png"], "/no/such' of", _config(lambda d: None)
    ),
    "graph -o a folder": Case(
        ["graph", "{cfg}", "-o", "{dir}/sub.png"],
        "is a folder, not a file",
        lambda f, r: (f / "sub.png").mkdir(),
    ),
    "plot of a missing run": Case(["plot", "{dir}/nope", "-o", "{dir}/x.png"], "no such run directory", None),
    "plot --smooth 0": Case(
        ["plot", "{run}", "-o", "{dir}/x.png", "--smooth", "0"],
        "argument --smooth: expected an integer >= 1",
        None,
    ),
    # -- run directories -----------------------------------------------------------------
    "resume a run in use": Case(RESUME, "is in use by pid", _lock),
    "resume with another config": Case(
        RESUME, "was made with a different config: seed (0 -> 5)", _config(lambda d: d.update(seed=5))
    ),
    "status of a missing run": Case(["status", "{dir}/nope"], "no run directory at", None),
    "status of a folder that is no run": Case(["status", "{dir}"], "is not a rein2 run directory", None),
    "graph -o unwritable": Case(
        ["graph", "{cfg}", "-o", "/sys/rein2.png"],
        "argument -o/--output: cannot write '/sys/rein2.png'",
        None,
    ),
    # -- checkpoints: valid manifest, bad content ----------------------------------------
    "checkpoint missing": Case(RESUME, "no checkpoint at", _no_checkpoint),
    "manifest empty": Case(
        RESUME,
        "invalid manifest: it does not list state.json, arrays.npz",
        _checkpoint_file("manifest.json", b"{}"),
    ),
    "manifest not json": Case(
        RESUME, "invalid manifest: Invalid JSON", _checkpoint_file("manifest.json", b"{not json")
    ),
    "manifest a list": Case(
        RESUME,
        "invalid manifest: Input should be an object",
        _checkpoint_file("manifest.json", b"[1, 2]"),
    ),
    "manifest escapes the folder": Case(
        RESUME,
        "lists the path '../result.json'",
        _checkpoint_file(
            "manifest.json",
            json.dumps({"state.json": "0" * 64, "arrays.npz": "0" * 64, "../result.json": "0" * 64}).encode(),
        ),
    ),
    "file altered": Case(
        RESUME,
        "is corrupt: arrays.npz is missing or altered",
        _checkpoint_file("arrays.npz", b"garbage", rehash=False),
    ),
    "unlisted file": Case(
        RESUME,
        "is corrupt: extra.bin is not in its manifest",
        lambda f, r: (r / "checkpoint" / "extra.bin").write_bytes(b"x") and None,
    ),
    "state lacks agents": Case(
        RESUME, "invalid state.json: agents: Field required", _state(lambda s: s.pop("agents"))
    ),
    "state negative meta_steps": Case(
        RESUME,
        "invalid state.json: meta_steps: Input should be greater than or equal to 0",
        _state(lambda s: s.update(meta_steps=-3)),
    ),
    "state not an object": Case(
        RESUME, "invalid state.json: Input should be an object", _state(lambda s: [1, 2])
    ),
    "state bad rng": Case(
        RESUME,
        "invalid state.json: envs.meta.rng: Input should be a valid dictionary",
        _state(lambda s: s["envs"]["meta"].update(rng=5)),
    ),
    "state fingerprint edited": Case(
        RESUME, "was made with a different config", _state(lambda s: s.update(fingerprint="0" * 64))
    ),
    "model zip garbage": Case(
        RESUME,
        "is corrupt: models/meta.zip is not a zip file",
        _checkpoint_file("models/meta.zip", b"garbage"),
    ),
    "arrays garbage": Case(RESUME, "cannot be read (arrays.npz", _checkpoint_file("arrays.npz", b"garbage")),
}


def _hashes(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


_HELD: list[RunLock] = []


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_is_one_line_exit_2_and_changes_nothing(
    name: str, finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = CASES[name]
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    if "{run}" in case.argv:
        (run / "result.json").unlink()  # an unfinished run
    cfg_dir = tmp_path / "cfg"
    cfg_dir.mkdir()
    _write_config(cfg_dir)
    if case.prepare is not None:
        case.prepare(cfg_dir, run)
    argv = [
        a.replace("{cfg}", str(cfg_dir / "c.yaml"))
        .replace("{dir}", str(cfg_dir))
        .replace("{run}", str(run))
        .replace("{zip}", str(run / "prepared" / "inner.zip"))
        for a in case.argv
    ]
    before = _hashes(tmp_path)
    try:
        code = cli.main(argv)
        after = _hashes(tmp_path)
    finally:
        while _HELD:
            _HELD.pop().release()
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    assert case.expect in err, err
    assert after == before


def test_good_yaml_still_loads(tmp_path: Path) -> None:
    """The guards refuse abuse only: merge keys may override, a few aliases are fine."""
    from rein2_tiers.config.load import load_yaml

    text = "base: &b {x: 1, y: 2}\nuse:\n  <<: *b\n  y: 3\nlist: [*b, *b]\n"
    assert load_yaml(text) == {
        "base": {"x": 1, "y": 2},
        "use": {"x": 1, "y": 3},
        "list": [{"x": 1, "y": 2}] * 2,
    }
    data = {**tiny_dict(), "name": "café"}
    (tmp_path / "c.yaml").write_bytes(("\ufeff" + yaml.safe_dump(data, allow_unicode=True)).encode())  # a BOM
    assert load_config(tmp_path / "c.yaml").name == "café"
