"""benchmarks/update_stability.py finds a collapse that a snapshot window misses, and the largest update."""

from __future__ import annotations

from pathlib import Path

from conftest import bench_script

update_stability = bench_script("update_stability")


def test_a_mid_run_collapse_is_the_worst_block_and_the_largest_kl_is_read_from_sb3(tmp_path: Path) -> None:
    scores = [100.0] * 50 + [500.0] * 50 + [40.0] * 50 + [500.0] * 50  # one row per 5 meta-steps
    rows = ["meta_step,inner_steps,score,best,reward"]
    rows += [f"{5 * (i + 1)},{i},{s},{s},0" for i, s in enumerate(scores)]
    (tmp_path / "t-base-s0.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "t-amsgrad-s0.csv").write_text("\n".join(rows[:1] + rows[1:101]) + "\n")
    log = tmp_path / "runs" / "t-base-s0" / "sb3" / "meta"
    log.mkdir(parents=True)
    log.joinpath("progress.csv").write_text("rein2/meta_step,train/approx_kl\n1,\n4,0.0\n8,43.5\n12,2.0\n")

    base, amsgrad = update_stability.rows(tmp_path, "base"), update_stability.rows(tmp_path, "amsgrad")

    assert base == ["| t-base-s0 | 100, 500, 40, 500 | 40.0 | 43.50 | 2 | 1 |"]
    assert amsgrad == ["| t-amsgrad-s0 | 100, 500 | 500.0 | - | - | - |"]  # no run directory: no SB3 log
