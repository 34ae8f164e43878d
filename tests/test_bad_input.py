"""The bad-input table, configs and arguments: every mistake is one line, exit code 2, and touches nothing.

The harness is ``bad_input.run_case`` (every file, folder and link under the case's folder,
a sibling finished run included, is the same after as before). Files from elsewhere (run
directories, checkpoints, agent zips, node ids that try to be paths, a config path that is no
config file) and the YAML a guard must still accept are in ``test_bad_input_paths.py``; sizes
under an address-space limit in ``test_memory_bounds.py``.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from bad_input import (
    EVAL,
    N0,
    N1,
    READ_ONLY,
    TRAIN,
    Case,
    bomb,
    config,
    file,
    finished_run,
    leaf_kwargs,
    meta,
    meta_kwargs,
    run_case,
    text,
)

L1 = "hierarchy.nodes[1]"


def _leaf_env(**kwargs: object) -> object:
    return lambda d: d["hierarchy"]["nodes"][1].update(env={"id": "CartPole-v1", "kwargs": kwargs})


def _outer(**values: object) -> object:
    return lambda d: meta(d)["outer"].update(values)


CASES: dict[str, Case] = {
    # -- YAML ----------------------------------------------------------------------------
    "yaml broken": Case(["validate", "{cfg}"], "line 3, column 1: broken YAML", text("a: [1,\nb: 2\n")),
    "yaml duplicate key": Case(
        ["validate", "{cfg}"],
        "line 4: duplicate key 'train' (first at line 2)",
        text("seed: 0\ntrain: {meta_steps: 3}\nname: x\ntrain: {meta_steps: 5}\n"),
    ),
    "yaml duplicate nested key": Case(
        TRAIN,
        "line 2: duplicate key 'episodes' (first at line 1)",
        text("evaluation: {episodes: 3,\n  episodes: 4}\n"),
    ),
    "yaml alias bomb": Case(
        ["validate", "{cfg}"], "YAML nodes (aliases expanded); at most 100,000", text(bomb())
    ),
    "yaml too many aliases": Case(
        ["validate", "{cfg}"],
        "YAML aliases; at most 100",
        text("a: &a 1\nb: [" + ", ".join(["*a"] * 150) + "]\n"),
    ),
    "yaml not utf-8": Case(
        ["validate", "{cfg}"], "line 2: not UTF-8 text (byte 0xe9", text(b"seed: 0\nname: caf\xe9\n")
    ),
    "yaml nested too deep": Case(
        ["validate", "{cfg}"], "nested", text("a: " + "[" * 3000 + "]" * 3000 + "\n")
    ),
    "yaml not a mapping": Case(
        ["validate", "{cfg}"], "the config must be a mapping, got list", text("- 1\n- 2\n")
    ),
    "yaml python tag": Case(
        ["validate", "{cfg}"],
        "broken YAML: could not determine a constructor",
        text("a: !!python/object:os.system x\n"),
    ),
    "float string 1e-3": Case(
        TRAIN, "learning_rate: got the string '1e-3'", config(meta_kwargs(learning_rate="1e-3"))
    ),
    "unknown key": Case(
        TRAIN, "evaluation.bogus: unknown key", config(lambda d: d["evaluation"].update(bogus=1))
    ),
    "seed negative in yaml": Case(
        TRAIN, "seed: Input should be greater than or equal to 0", config(lambda d: d.update(seed=-1))
    ),
    # -- learner settings pydantic accepts but SB3/torch refuse -----------------------------
    "net_arch negative": Case(
        TRAIN,
        f"{N1}.net_arch[0]: Input should be greater",
        config(lambda d: d["hierarchy"]["nodes"][1]["learner"].update(net_arch=[-3])),
    ),
    "net_arch zero": Case(
        ["validate", "{cfg}"],
        f"{N0}.net_arch[0]: Input should be greater",
        config(lambda d: meta(d)["learner"].update(net_arch=[0])),
    ),
    "learning_rate negative": Case(
        ["validate", "{cfg}"],
        f"{N0}.kwargs.learning_rate: must be > 0, got -0.001",
        config(meta_kwargs(learning_rate=-0.001)),
    ),
    "learning_rate zero": Case(
        TRAIN, f"{N0}.kwargs.learning_rate: must be > 0", config(meta_kwargs(learning_rate=0.0))
    ),
    "learning_rate nan": Case(
        TRAIN,
        f"{N0}.kwargs.learning_rate: must be a finite number",
        config(meta_kwargs(learning_rate=float("nan"))),
    ),
    "gamma above 1": Case(TRAIN, f"{N0}.kwargs.gamma: must be <= 1, got 1.5", config(meta_kwargs(gamma=1.5))),
    "n_steps zero": Case(
        TRAIN, f"{N0}.kwargs.n_steps: must be an integer >= 1, got 0", config(meta_kwargs(n_steps=0))
    ),
    "batch_size zero": Case(
        TRAIN, f"{N0}.kwargs.batch_size: must be an integer >= 1", config(meta_kwargs(batch_size=0))
    ),
    "batch_size one (SB3 assert)": Case(
        TRAIN,
        f"{N0}: PPO refuses these settings: `batch_size` must be greater than 1",
        config(meta_kwargs(batch_size=1)),
    ),
    "n_epochs a string": Case(
        TRAIN, f"{N0}.kwargs.n_epochs: must be an integer, got 'ten'", config(meta_kwargs(n_epochs="ten"))
    ),
    "unknown SB3 keyword": Case(
        ["validate", "{cfg}"],
        f"{N0}.kwargs.bogus_kw: PPO takes no argument 'bogus_kw'",
        config(meta_kwargs(bogus_kw=3)),
    ),
    "A2C keyword on PPO": Case(
        TRAIN, f"{N0}.kwargs.use_rms_prop: PPO takes no argument", config(meta_kwargs(use_rms_prop=True))
    ),
    "reserved seed keyword": Case(
        TRAIN, f"{N0}.kwargs.seed: rein2_tiers sets 'seed' itself", config(meta_kwargs(seed=3))
    ),
    "unknown policy": Case(
        TRAIN,
        f"{N0}.policy: PPO has no policy 'MlpPolicyy'",
        config(lambda d: meta(d)["learner"].update(policy="MlpPolicyy")),
    ),
    "policy_kwargs unknown": Case(
        TRAIN,
        f"{N0}.kwargs.policy_kwargs.wings: ActorCriticPolicy takes no argument",
        config(meta_kwargs(policy_kwargs={"wings": 2})),
    ),
    "policy_kwargs activation string": Case(
        TRAIN,
        f"{N0}.kwargs.policy_kwargs.activation_fn: takes a Python class",
        config(meta_kwargs(policy_kwargs={"activation_fn": "Tanh"})),
    ),
    "policy_kwargs net_arch twice": Case(
        TRAIN,
        f"{N0}.kwargs.policy_kwargs.net_arch: give net_arch once",
        config(meta_kwargs(policy_kwargs={"net_arch": [8]})),
    ),
    "dqn exploration_fraction": Case(
        TRAIN,
        f"{N1}.kwargs.exploration_fraction: must be <= 1",
        config(leaf_kwargs(exploration_fraction=2.0)),
    ),
    "dqn train_freq": Case(
        TRAIN,
        f"{N1}.kwargs.train_freq: must be an integer >= 1 or [n, 'step' | 'episode']",
        config(leaf_kwargs(train_freq=[4, "week"])),
    ),
    "dqn as meta-learner": Case(
        TRAIN,
        f"{N0}.algo: dqn cannot act in its outer env",
        config(lambda d: meta(d)["learner"].update(algo="dqn", kwargs={})),
    ),
    "sac leaf on CartPole": Case(
        TRAIN,
        f"{N1}.algo: sac cannot act in the env 'CartPole-v1'",
        config(lambda d: d["hierarchy"]["nodes"][1]["learner"].update(algo="sac")),
    ),
    "unknown backend": Case(
        ["train", "{cfg}", "--out", "{dir}/out", "--backend", "gpu"],
        "evaluation.backend: unknown backend 'gpu'",
        config(lambda d: None),
    ),
    "env kwargs unknown": Case(
        TRAIN,
        "hierarchy.nodes[1].env.kwargs: gymnasium cannot make 'CartPole-v1': CartPoleEnv.__init__() got an",
        config(
            lambda d: d["hierarchy"]["nodes"][1].update(env={"id": "CartPole-v1", "kwargs": {"bogus": 1}})
        ),
    ),
    "env max_episode_steps negative": Case(
        ["validate", "{cfg}"],
        "hierarchy.nodes[1].env.kwargs: max_episode_steps must be an integer in [1, 1,000,000]",
        config(
            lambda d: d["hierarchy"]["nodes"][1].update(
                env={"id": "CartPole-v1", "kwargs": {"max_episode_steps": -5}}
            )
        ),
    ),
    # -- CLI arguments -------------------------------------------------------------------
    "train --seed -5": Case(
        [*TRAIN, "--seed", "-5"],
        "argument --seed: expected an integer >= 0, got -5",
        config(lambda d: None),
    ),
    "train --seed abc": Case(
        [*TRAIN, "--seed", "abc"], "argument --seed: expected an integer, got 'abc'", config(lambda d: None)
    ),
    "train --out with --resume": Case(
        [*TRAIN, "--resume", "{run}"], "argument --resume: not allowed with argument --out", None
    ),
    "evaluate --seed -1": Case(
        [*EVAL, "--seed", "-1"], "argument --seed: expected an integer >= 0, got -1", None
    ),
    "run name with a slash": Case(
        TRAIN, "is not a folder name", config(lambda d: d.update(name="../../elsewhere"))
    ),
    "run name ..": Case(TRAIN, "is not a folder name", config(lambda d: d.update(name=".."))),
    "train --meta-steps 0": Case(
        [*TRAIN, "--meta-steps", "0"],
        "argument --meta-steps: expected an integer >= 1, got 0",
        config(lambda d: None),
    ),
    "train --meta-steps -1": Case(
        [*TRAIN, "--meta-steps", "-1"],
        "argument --meta-steps: expected an integer >= 1, got -1",
        config(lambda d: None),
    ),
    "train unknown option": Case(
        [*TRAIN, "--metasteps", "3"], "unrecognized arguments: --metasteps 3", config(lambda d: None)
    ),
    "train --out is a file": Case(
        ["train", "{cfg}", "--out", "{dir}/afile"], "--out: '", file("afile", b"x")
    ),
    "train --out under a file": Case(
        ["train", "{cfg}", "--out", "{dir}/afile/sub"], "is a file, not a folder", file("afile", b"x")
    ),
    "train --out read-only": Case(
        ["train", "{cfg}", "--out", str(READ_ONLY)],
        f"--out: cannot create folder '{READ_ONLY}'",
        config(lambda d: None),
    ),
    "train --resume missing": Case(
        ["train", "{cfg}", "--resume", "{dir}/nope"], "--resume: no run directory at", config(lambda d: None)
    ),
    "evaluate --episodes 0": Case(
        [*EVAL[:-1], "0"], "argument --episodes: expected an integer in [1, 100000], got 0", None
    ),
    "evaluate --env unknown": Case(
        ["evaluate", "{zip}", "--env", "NoSuchEnv-v0"], "env: unknown gymnasium env 'NoSuchEnv-v0'", None
    ),
    "evaluate --env missing": Case(
        ["evaluate", "{zip}"], "the following arguments are required: --env", None
    ),
    "graph -o out.xyz": Case(
        ["graph", "{cfg}", "-o", "{dir}/out.xyz"], "argument -o/--output: '", config(lambda d: None)
    ),
    "graph -o missing folder": Case(
        ["graph", "{cfg}", "-o", "{dir}/no/such/out.png"], "/no/such' of", config(lambda d: None)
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
    # -- bounded time and memory, one line where a traceback was --------------------
    "max_episode_steps -1 (hang)": Case(
        ["validate", "{cfg}"],
        f"{L1}.env.kwargs: max_episode_steps must be an integer in [1, 1,000,000]",
        config(_leaf_env(max_episode_steps=-1)),
    ),
    "max_episode_steps 10**12": Case(
        TRAIN,
        "max_episode_steps must be an integer in [1, 1,000,000]",
        config(_leaf_env(max_episode_steps=10**12)),
    ),
    "render_mode human": Case(
        TRAIN,
        f"{L1}.env.kwargs: render_mode 'human': rein2 evaluates agents without rendering",
        config(_leaf_env(render_mode="human")),
    ),
    "episodes 10**12": Case(
        TRAIN,
        "evaluation.episodes: Input should be less than or equal to 100000",
        config(lambda d: d["evaluation"].update(episodes=10**12)),
    ),
    "final_episodes 10**12": Case(
        TRAIN,
        "evaluation.final_episodes: Input should be less than or equal to 100000",
        config(lambda d: d["evaluation"].update(final_episodes=10**12)),
    ),
    "recheck_episodes 10**9": Case(
        TRAIN,
        "evaluation.recheck_episodes: Input should be less than or equal to 100000",
        config(lambda d: d["evaluation"].update(recheck_episodes=10**9)),
    ),
    "n_envs 10**6": Case(
        TRAIN,
        "train.n_envs: Input should be less than or equal to 1024",
        config(lambda d: d["train"].update(n_envs=10**6)),
    ),
    "n_envs x episodes": Case(
        TRAIN,
        "train.n_envs x evaluation.episodes = 512,000 episodes run at once; at most 100,000",
        config(lambda d: (d["train"].update(n_envs=512), d["evaluation"].update(episodes=1000))),
    ),
    "net_arch [10**7]": Case(
        TRAIN,
        f"{N1}.net_arch[0]: Input should be less than or equal to 16384",
        config(lambda d: d["hierarchy"]["nodes"][1]["learner"].update(net_arch=[10**7])),
    ),
    "net_arch too many weights": Case(
        TRAIN,
        "has 200,000,000 weights between its hidden layers (0.8 GB of float32 per copy)",
        config(lambda d: d["hierarchy"]["nodes"][1]["learner"].update(net_arch=[10_000] * 3)),
    ),
    "action_bound 1e308": Case(
        TRAIN,
        "hierarchy.nodes[0].outer.action_bound: Input should be less than or equal to 1000000",
        config(_outer(action_bound=1e308)),
    ),
    "action_scale inf": Case(
        TRAIN,
        "hierarchy.nodes[0].outer.action_scale: Input should be a finite number",
        config(_outer(action_scale=float("inf"))),
    ),
    "child_weights nan": Case(
        TRAIN,
        "hierarchy.nodes[0].outer.child_weights.inner: Input should be a finite number",
        config(_outer(aggregate="weighted", child_weights={"inner": float("nan")})),
    ),
    "child_weights 0": Case(
        TRAIN,
        "hierarchy.nodes[0].outer: child_weights are all 0",
        config(_outer(aggregate="weighted", child_weights={"inner": 0.0})),
    ),
    "reference random == solved": Case(
        TRAIN,
        f"{L1}.reference: solved and random are both 10: normalising would divide by zero",
        config(
            lambda d: (
                _outer(normalize=True)(d),
                d["hierarchy"]["nodes"][1].update(reference={"random": 10.0, "solved": 10.0}),
            )
        ),
    ),
    "reference nan": Case(
        TRAIN,
        f"{L1}.reference.random: Input should be a finite number",
        config(
            lambda d: d["hierarchy"]["nodes"][1].update(reference={"random": float("nan"), "solved": 1.0})
        ),
    ),
    "learning_rate_times_k inf": Case(
        TRAIN,
        f"{N0}.learning_rate_times_k: Input should be a finite number",
        config(lambda d: meta(d)["learner"].update(learning_rate_times_k=float("inf"))),
    ),
    "ent_coef 1e300": Case(
        TRAIN, f"{N0}.kwargs.ent_coef: must be <= 1000, got 1e+300", config(meta_kwargs(ent_coef=1e300))
    ),
    "log_std_init 1e9": Case(
        TRAIN,
        f"{N0}.kwargs.policy_kwargs.log_std_init: must be <= 20",
        config(meta_kwargs(policy_kwargs={"log_std_init": 1e9})),
    ),
    "run name too long": Case(
        TRAIN, "too long for a folder name", config(lambda d: d.update(name="r" * 300))
    ),
}


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return finished_run(tmp_path_factory)


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_is_one_line_exit_2_and_changes_nothing(
    name: str, finished: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run_case(CASES[name], finished, tmp_path, capsys)
