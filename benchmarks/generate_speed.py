"""Wall time and peak memory of ``rein2 generate`` on CartPole-family members (docs/record/transfer.md).

Each member runs as its own ``rein2 generate`` process (the command a user types: interpreter start,
imports, probe, adaptation, confirmation, export), timed from outside; its peak resident memory is
the child's ``ru_maxrss`` (``os.wait4``). ``--in-process`` also times the ``rein2_tiers.generate``
call alone, after the imports, in this process.

    python benchmarks/generate_speed.py --seeds 10 13 --in-process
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
SUMMARY = re.compile(r"(a|NOT a) confirmed solver \(([-\d.]+) .*how: (\S+)\); ([\d,]+) inner")


def cli_run(top: str, kwargs: dict, seed: int, budget: int, out: Path) -> dict:
    """One ``rein2 generate`` process: wall seconds, peak RSS (MiB) and what it printed."""
    task = f"CartPoleFamily-v0:{json.dumps(kwargs)}"
    argv = [sys.executable, "-m", "rein2_tiers.cli", "generate", top, "--task", task]
    argv += ["--seed", str(seed), "--budget", str(budget), "-o", str(out)]
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=err, text=True)
        stdout = proc.stdout.read()  # type: ignore[union-attr]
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
        "solved": solved == "a",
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
    import resource

    # Linux keeps ru_maxrss across fork + exec: a child's peak is at least this process's at the fork.
    floor = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak MiB of each rein2 generate process (a floor of {floor:.0f} MiB: this process's own)")
    print(
        f"{'member':<24} {'seed':>4} {'how':>10} {'inner steps':>11} {'score':>7} {'solver':>6} "
        f"{'CLI s':>6} {'peak MiB':>8}"
    )
    runs = [(seed, name) for seed in args.seeds for name in args.members]
    with tempfile.TemporaryDirectory() as tmp:
        for seed, name in runs:
            r = cli_run(args.top, members[name], seed, args.budget, Path(tmp) / "agent.zip")
            print(
                f"{name:<24} {seed:>4} {r['how']:>10} {r['inner_steps']:>11,} {r['score']:>7.1f} "
                f"{'yes' if r['solved'] else 'no':>6} {r['seconds']:>6.1f} {r['peak_mib']:>8.0f}",
                flush=True,
            )
        if args.in_process:  # after every child: their peaks are not raised by this process's imports
            start = time.perf_counter()
            import rein2_tiers

            print(f"in this process: imports {time.perf_counter() - start:.1f} s; each call:")
            for seed, name in runs:
                start = time.perf_counter()
                rein2_tiers.generate(
                    args.top, members[name], out=Path(tmp) / "b.zip", seed=seed, budget=args.budget
                )
                print(f"{name:<24} {seed:>4} {time.perf_counter() - start:>6.2f} s", flush=True)
            peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            print(f"this process (imports + every call): peak {peak:.0f} MiB")


if __name__ == "__main__":
    main()
