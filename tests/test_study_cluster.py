"""``rein2 study run --address`` on a real two-node Ray cluster (this machine), a node killed mid-trial.

The head and a second node are started the usual way (``ray start --head``, ``ray start --address``),
each in its own session with its own free ports and temp folder, so the test clashes with no other
Ray on the machine; everything they started is killed by process id in a ``finally``. Two trials of
one config (variants ``a`` and ``b`` with no overrides: the same run), one per node. When the trial
on the worker node has a checkpoint, that node is killed; the driver re-queues the trial, it resumes
on the head from its checkpoint and its CSV equals the uninterrupted twin's.
"""

from __future__ import annotations

import json
import os
import secrets
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from conftest import ROOT

STUDY = """name: cluster
trials:
  - config: {config}
    seeds: [0]
    meta_steps: 1000
    overrides: {{train.checkpoint_every: 50}}
    variants: {{a: {{}}, b: {{}}}}
"""


def _free_ports(n: int) -> list[int]:
    socks = [socket.socket() for _ in range(n)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


WORKER_PORTS = 40
"""A node's worker ports: its seventh port and the next ``WORKER_PORTS``."""


def _cluster_ports() -> list[int]:
    """Free ports for the cluster (GCS, client server, then seven per node: ``_node_args``), none of
    them inside a node's worker ports (Ray refuses to start a node whose components share a port)."""
    while True:
        ports = _free_ports(16)
        windows = [range(p, p + WORKER_PORTS + 1) for p in (ports[8], ports[15])]
        shared = [p for w in windows for p in ports if p in w and p != w.start]
        if not shared and not set(windows[0]) & set(windows[1]):
            return ports


def _children() -> dict[int, list[int]]:
    """ppid -> pids, from /proc."""
    out: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            out.setdefault(ppid, []).append(int(entry.name))
    return out


def _tree(pid: int) -> list[int]:
    """``pid`` and every process below it."""
    kids, todo, seen = _children(), [pid], []
    while todo:
        p = todo.pop()
        seen.append(p)
        todo += kids.get(p, [])
    return seen


def _kill_tree(pid: int, sig: int = signal.SIGKILL) -> None:
    for p in reversed(_tree(pid)):
        try:
            os.kill(p, sig)
        except ProcessLookupError:
            pass


def _start_node(args: list[str], env: dict[str, str], log: Path) -> subprocess.Popen[bytes]:
    """``ray start ... --block`` in its own session, its output in ``log``."""
    with open(log, "wb") as f:
        return subprocess.Popen(
            ["ray", "start", "--block", "--disable-usage-stats", *args],
            stdout=f,
            stderr=subprocess.STDOUT,
            env=env,
            start_new_session=True,
        )


def _wait_until(ready: Callable[[], bool], proc: subprocess.Popen[bytes], log: Path) -> None:
    deadline = time.time() + 90
    while not ready():
        if proc.poll() is not None or time.time() > deadline:
            raise AssertionError(f"ray start failed:\n{log.read_text(errors='replace')[-2000:]}")
        time.sleep(0.2)


def _started(log: Path) -> Callable[[], bool]:
    return lambda: "Ray runtime started" in log.read_text(errors="replace")


def _listening(port: int) -> Callable[[], bool]:
    def ready() -> bool:
        with socket.socket() as s:
            return s.connect_ex(("127.0.0.1", port)) == 0

    return ready


def _node_args(ports: list[int]) -> list[str]:
    return [
        "--num-cpus=1",
        "--node-ip-address=127.0.0.1",
        f"--node-manager-port={ports[0]}",
        f"--object-manager-port={ports[1]}",
        f"--dashboard-agent-listen-port={ports[2]}",
        f"--dashboard-agent-grpc-port={ports[3]}",
        f"--metrics-export-port={ports[4]}",
        f"--runtime-env-agent-port={ports[5]}",
        f"--min-worker-port={ports[6]}",
        f"--max-worker-port={ports[6] + WORKER_PORTS}",
    ]


def _lock_pid(runs: Path, trial: str) -> int | None:
    try:
        return int((runs / ".locks" / trial / ".lock").read_text().strip() or 0) or None
    except (OSError, ValueError):
        return None


@pytest.mark.ray
@pytest.mark.slow
def test_a_killed_worker_node_costs_only_the_work_since_the_checkpoint(tmp_path: Path) -> None:
    ray_tmp = tempfile.mkdtemp(prefix="rc")  # short: Ray's socket paths live below it
    study = tmp_path / "cluster.yaml"
    study.write_text(STUDY.format(config=ROOT / "configs" / "tiny_two_tier.yaml"))
    results = tmp_path / "results"
    runs = results / "cluster" / "runs"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    env.update(RAY_USAGE_STATS_ENABLED="0", RAY_health_check_period_ms="500")
    # Ray >= 2.61 authenticates every cluster by a token the nodes and the driver share; set one
    # explicitly (older Ray ignores both), so no node looks for ~/.ray/auth_token
    env.update(RAY_AUTH_MODE="token", RAY_AUTH_TOKEN=secrets.token_hex(32))
    gcs, client, *ports = _cluster_ports()
    procs: list[subprocess.Popen[bytes]] = []
    driver = None
    try:
        head_args = ["--head", f"--port={gcs}", f"--ray-client-server-port={client}", f"--temp-dir={ray_tmp}"]
        head_args += ["--include-dashboard=false", *_node_args(ports[:7])]
        head = _start_node(head_args, env, tmp_path / "head.log")
        procs.append(head)
        _wait_until(_listening(gcs), head, tmp_path / "head.log")  # the head's GCS: the second node can join
        address = f"127.0.0.1:{gcs}"
        worker = _start_node([f"--address={address}", *_node_args(ports[7:])], env, tmp_path / "worker.log")
        procs.append(worker)
        _wait_until(_started(tmp_path / "head.log"), head, tmp_path / "head.log")
        _wait_until(_started(tmp_path / "worker.log"), worker, tmp_path / "worker.log")
        driver_log = tmp_path / "driver.log"
        command = [sys.executable, "-m", "rein2_tiers.cli", "study", "run", str(study)]
        with open(driver_log, "wb") as f:
            driver = subprocess.Popen(
                [*command, "--address", address, "--results", str(results)],
                stdout=f,
                stderr=subprocess.STDOUT,
                env=env,
                cwd=tmp_path,
            )
        trials = ["tiny_two_tier-a-s0", "tiny_two_tier-b-s0"]
        victim = None
        deadline = time.time() + 120
        while victim is None:
            assert time.time() < deadline and driver.poll() is None, driver_log.read_text()
            on_worker = set(_tree(worker.pid))
            for trial in trials:
                pid = _lock_pid(runs, trial)
                if pid in on_worker and (runs / trial / "checkpoint" / "manifest.json").is_file():
                    victim = trial
            time.sleep(0.2)
        _kill_tree(worker.pid)  # the node and its trial, mid-run
        worker.wait()
        assert driver.wait(timeout=180) == 0, driver_log.read_text()
    finally:
        if driver is not None and driver.poll() is None:
            driver.kill()
        for proc in procs:
            _kill_tree(proc.pid, signal.SIGTERM)
        time.sleep(1.0)
        for proc in procs:
            _kill_tree(proc.pid)
            proc.wait()
    log = driver_log.read_text()
    assert f"requeued {victim}" in log, log
    twin = next(t for t in trials if t != victim)
    out = results / "cluster"
    interrupted = json.loads((out / f"{victim}.json").read_text())
    whole = json.loads((out / f"{twin}.json").read_text())
    assert interrupted["requeued"] == 1 and interrupted["resumed_from"] >= 50, interrupted
    assert whole["resumed_from"] is None and "requeued" not in whole
    assert interrupted["meta_steps"] == whole["meta_steps"] == 1000
    assert (out / f"{victim}.csv").read_text() == (out / f"{twin}.csv").read_text()
    assert interrupted["leaves"] == whole["leaves"]
