"""A small Optuna study of the meta-learner's settings, the RL Zoo way, on the tuning seeds only.

Each trial samples the meta-learner's hyperparameters and the outer-env formulation, trains
the config on the tuning seeds (0, 1, 2 by default: never the seeds a final table reports),
and scores the trial by the mean generated-agent score over every meta-step of every seed
(the area under the learning curve, so early and late learning both count). A trial whose
first seeds fall below the median of earlier trials is pruned. Every trial, pruned or not,
is appended to ``trials.jsonl`` beside the Optuna database, so the report lists them all.

    python benchmarks/tune.py configs/cartpole_ppo_dqn.yaml --trials 40 --meta-steps 1000 \
        --out benchmarks/results/tune/cartpole_ppo

Run the same command in a second shell to use a second core: both share the SQLite study.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

try:
    import optuna
except ModuleNotFoundError:
    print(
        "benchmarks/tune.py needs Optuna: install the [bench] extra: pip install -e '.[bench]'",
        file=sys.stderr,
    )
    sys.exit(2)
import torch
import yaml

from rein2_tiers.config import parse_config
from rein2_tiers.run import train
from rein2_tiers.study.format import read_progress


def sample(trial: optuna.Trial, algo: str, obs_bounds: bool = False) -> dict[str, Any]:
    """The search space: meta-learner hyperparameters and the outer formulation."""
    params: dict[str, Any] = {
        "observation": trial.suggest_categorical("observation", ["difference", "zeros", "state"]),
        "learning_rate": trial.suggest_float("learning_rate", 1e-4, 3e-2, log=True),
        "log_std_init": trial.suggest_float("log_std_init", -2.0, 0.5),
        "action_scale": trial.suggest_categorical("action_scale", [0.5, 1.0, 2.0]),
        "action_mode": trial.suggest_categorical("action_mode", ["offset", "absolute"]),
        "n_steps": trial.suggest_categorical("n_steps", [4, 8, 16, 32]),
    }
    if algo == "ppo":
        params["n_epochs"] = trial.suggest_categorical("n_epochs", [1, 5, 10, 20])
        params["clip_range"] = trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3])
    if obs_bounds:
        params["scale_by_obs_bounds"] = trial.suggest_categorical("scale_by_obs_bounds", [False, True])
    return params


def apply(data: dict[str, Any], params: dict[str, Any], seed: int, meta_steps: int) -> dict[str, Any]:
    """The config dict with one trial's parameters written into its meta-learner node."""
    meta = data["hierarchy"]["nodes"][0]
    kwargs = meta["learner"]["kwargs"]
    kwargs["learning_rate"] = params["learning_rate"]
    kwargs["n_steps"] = params["n_steps"]
    kwargs.setdefault("policy_kwargs", {})["log_std_init"] = params["log_std_init"]
    if "n_epochs" in params:
        kwargs["n_epochs"] = params["n_epochs"]
        kwargs["clip_range"] = params["clip_range"]
        kwargs["batch_size"] = params["n_steps"]
    meta["outer"].update(
        observation=params["observation"],
        action_scale=params["action_scale"],
        action_mode=params["action_mode"],
    )
    if "scale_by_obs_bounds" in params:
        meta["outer"]["scale_by_obs_bounds"] = params["scale_by_obs_bounds"]
    data["seed"] = seed
    data["train"].update(
        meta_steps=meta_steps, progress_bar=False, log_formats=["csv"], checkpoint_every=meta_steps
    )
    return data


def run_seed(base: dict[str, Any], params: dict[str, Any], seed: int, meta_steps: int) -> dict[str, Any]:
    cfg = parse_config(apply(json.loads(json.dumps(base)), params, seed, meta_steps))
    leaf = cfg.hierarchy.nodes[-1].id
    with tempfile.TemporaryDirectory() as out:
        result = train(cfg, out_dir=out)
        scores = read_progress(result.run_dir / "meta_steps" / "progress.csv")[f"{leaf}/score"]
    return {
        "seed": seed,
        "auc": float(scores.mean()),
        "first_75": float(scores[:75].mean()),
        "last_100": float(scores[-100:].mean()),
        "prepared": result.leaves[leaf].mean,
        "inner_steps": result.inner_steps,
    }


def _fmt(key: str, value: Any) -> str:
    return f"{key}={value:.3g}" if isinstance(value, float) else f"{key}={value}"


def report(out: Path) -> str:
    """Every trial of ``out/trials.jsonl`` as a markdown table, best first."""
    trials = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines() if line]
    trials.sort(key=lambda t: -np.mean([s["auc"] for s in t["per_seed"]]) if t["per_seed"] else 0.0)
    lines = [
        "| trial | status | mean score, meta-steps 1-T (per seed) | last 100 (per seed) | parameters |",
        "|---|---|---|---|---|",
    ]
    for t in trials:
        auc = [s["auc"] for s in t["per_seed"]]
        last = " / ".join(f"{s['last_100']:.0f}" for s in t["per_seed"])
        params = ", ".join(_fmt(k, v) for k, v in t["params"].items())
        mean = f"**{np.mean(auc):.1f}** ({' / '.join(f'{a:.0f}' for a in auc)})" if auc else "—"
        lines.append(f"| {t['trial']} | {t['status'][:60]} | {mean} | {last} | {params} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config")
    parser.add_argument("--trials", type=int, default=40, help="trials this process runs")
    parser.add_argument("--meta-steps", type=int, default=1000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--out", required=True, help="folder of the study database and trials.jsonl")
    parser.add_argument("--sampler-seed", type=int, default=0, help="give a second process another one")
    parser.add_argument("--report", action="store_true", help="print every trial as markdown and exit")
    parser.add_argument(
        "--obs-bounds", action="store_true", help="also search outer.scale_by_obs_bounds (on or off)"
    )
    args = parser.parse_args()
    out = Path(args.out)
    if args.report:
        print(report(out))
        return
    torch.set_num_threads(1)
    out.mkdir(parents=True, exist_ok=True)
    base = yaml.safe_load(Path(args.config).read_text())
    algo = base["hierarchy"]["nodes"][0]["learner"]["algo"]
    study = optuna.create_study(
        study_name=out.name,
        storage=f"sqlite:///{out / 'study.db'}",
        load_if_exists=True,
        direction="maximize",
        sampler=optuna.samplers.TPESampler(seed=args.sampler_seed, n_startup_trials=8),
        pruner=optuna.pruners.MedianPruner(n_startup_trials=8, n_warmup_steps=0),
    )

    def objective(trial: optuna.Trial) -> float:
        params, per_seed, start = sample(trial, algo, args.obs_bounds), [], time.time()
        status = "complete"
        try:
            for i, seed in enumerate(args.seeds):
                per_seed.append(run_seed(base, params, seed, args.meta_steps))
                trial.report(float(np.mean([s["auc"] for s in per_seed])), i)
                if i < len(args.seeds) - 1 and trial.should_prune():
                    status = "pruned"
                    raise optuna.TrialPruned()
        except optuna.TrialPruned:
            raise
        except Exception as err:  # a diverged or broken trial is a result too
            status = f"failed: {type(err).__name__}: {str(err)[:200]}"
            raise optuna.TrialPruned() from err
        finally:
            record = {
                "trial": trial.number,
                "params": params,
                "status": status,
                "per_seed": per_seed,
                "wall_s": round(time.time() - start, 1),
            }
            with open(out / "trials.jsonl", "a") as f:
                f.write(json.dumps(record) + "\n")
        return float(np.mean([s["auc"] for s in per_seed]))

    study.optimize(objective, n_trials=args.trials)
    print("best", study.best_trial.number, study.best_value, study.best_params)


if __name__ == "__main__":
    main()
