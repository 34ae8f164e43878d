"""Wall time and peak memory of ``rein2 generate`` on CartPole-family members (targets: docs/generate.md).

Each member runs as its own ``rein2 generate`` process (the command a user types: interpreter start,
imports, probe, adaptation, confirmation, export), timed from outside; its peak resident memory is
the child's ``ru_maxrss`` (``os.wait4``). ``--in-process`` also times the ``rein2_tiers.generate``
call alone, after the imports, in this process.

    python benchmarks/generate_speed.py
    python benchmarks/generate_speed.py --seeds 10 11 --members mirror reversed-angle-long
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_MEMBERS = ["mirror", "flip-angle-spin", "reversed-angle-long", "long-heavy-pole"]
SUMMARY = re.compile(
    r"(a confirmed solver|NOT a confirmed solver) \(([-\d.]+) .*how: (\S+)\); ([\d,]+) inner"
)


def cli_run(top: str, kwargs: dict, seed: int, budget: int, out: Path) -> dict:
    """One ``rein2 generate`` process: wall seconds, peak RSS (MiB) and what it printed."""
    task = f"CartPoleFamily-v0:{json.dumps(kwargs)}"
    argv = [sys.executable, "-m", "rein2_tiers.cli", "generate", top, "--task", task]
    argv += ["--seed", str(seed), "--budget", str(budget), "-o", str(out)]
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=err, text=True)
        assert proc.stdout is not None
        stdout = proc.stdout.read()
        _, status, usage = os.wait4(proc.pid, 0)  # the child's own rusage: its peak RSS
        seconds = time.perf_counter() - start
        proc.returncode = code = os.waitstatus_to_exitcode(status)
        err.seek(0)
        stderr = err.read()
    match = SUMMARY.search(stdout)
    if code != 0 or match is None:
        raise SystemExit(f"generate_speed: rein2 generate failed ({code}): {stderr.strip()}")
    solved, score, how, steps = match.groups()
    return {
        "seconds": seconds,
        "peak_mib": usage.ru_maxrss / 1024,
        "solved": solved.startswith("a "),
        "score": float(score),
        "how": how,
        "inner_steps": int(steps.replace(",", "")),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", default="cartpole-family")
    parser.add_argument("--members", nargs="+", default=DEFAULT_MEMBERS, help="hard held-out member names")
    parser.add_argument("--seeds", type=int, nargs="+", default=[10])
    parser.add_argument("--budget", type=int, default=20_000)
    parser.add_argument("--in-process", action="store_true", help="also time the API call alone")
    args = parser.parse_args()
    from rein2_tiers.inner.family import hard_heldout_members

    members = hard_heldout_members()
    print(
        f"{'member':<24} {'seed':>4} {'how':>10} {'inner steps':>11} {'score':>7} {'solver':>6} "
        f"{'CLI s':>6} {'peak MiB':>8}" + (f" {'call s':>6}" if args.in_process else "")
    )
    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            for name in args.members:
                r = cli_run(args.top, members[name], seed, args.budget, Path(tmp) / "agent.zip")
                line = (
                    f"{name:<24} {seed:>4} {r['how']:>10} {r['inner_steps']:>11,} {r['score']:>7.1f} "
                    f"{'yes' if r['solved'] else 'no':>6} {r['seconds']:>6.1f} {r['peak_mib']:>8.0f}"
                )
                if args.in_process:
                    import rein2_tiers

                    start = time.perf_counter()
                    rein2_tiers.generate(
                        args.top, members[name], out=Path(tmp) / "b.zip", seed=seed, budget=args.budget
                    )
                    line += f" {time.perf_counter() - start:>6.2f}"
                print(line, flush=True)
    if args.in_process:
        import resource

        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"this process (imports + in-process calls): peak {peak:.0f} MiB")


if __name__ == "__main__":
    main()
