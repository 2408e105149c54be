"""`gaitopt sweep` sharded over a real Slurm array job.

A 3 × 4 (V, D) telescoping work-cost map at 30 intervals runs as
`sbatch --array=0-3 --wait` of launch_scripts/slurm_sweep.sbatch (each task
takes its shard from SLURM_ARRAY_TASK_ID/COUNT), is merged with
`gaitopt sweep merge`, and must equal the same sweep run in one process:
the same winning structure and gait_class at every point, winning costs
within 1e-6 relative. The shards cover disjoint contiguous blocks of the
snake order, so a shard's first point starts without the neighbour the
single process had; an optimum that depends on its start beyond the
solver's tolerance (1e-8 on the KKT error) would show up here, which is why
the bound is 1e-6 and not bit-equality.
"""

from __future__ import annotations

import csv
import json
import re
import time
from pathlib import Path

import pytest

from conftest import GAITOPT, SBATCH_SCRIPT

FLAGS = [
    "--grid", "speed=[0.3,1.0,1.8]",
    "--grid", "stride_length=[0.6,0.9,1.2,1.5]",
    "--intervals", "30",
    "--starts", "1",
    # continuation blocks of 3 points: each of the 4 shards takes one whole
    # block, so every point has the same warm-start chain as in the
    # single-process run and the two must agree to solver round-off
    "--block", "3",
]
POINTS = 12
SHARDS = 4
REL = 1e-6


def table(d: Path) -> dict[str, list[dict]]:
    """points.csv of `d` as point_id -> rows."""
    out: dict[str, list[dict]] = {}
    with open(d / "points.csv", newline="") as f:
        for row in csv.DictReader(f):
            out.setdefault(row["point_id"], []).append(row)
    return out


def winner(rows: list[dict]) -> dict:
    w = [r for r in rows if r["winner"] == "true"]
    assert len(w) == 1, rows
    return w[0]


def assert_same_winners(a: dict, b: dict) -> None:
    assert sorted(a) == sorted(b)
    for pid in a:
        wa, wb = winner(a[pid]), winner(b[pid])
        assert (wa["speed"], wa["stride_length"]) == (wb["speed"], wb["stride_length"])
        assert (wa["structure"], wa["gait_class"]) == (wb["structure"], wb["gait_class"]), pid
        ca, cb = float(wa["cost"]), float(wb["cost"])
        assert abs(ca - cb) <= REL * max(abs(ca), abs(cb)), f"{pid}: {ca} vs {cb}"
        # every structure has its row, converged or not
        assert sorted(r["structure"] for r in a[pid]) == sorted(r["structure"] for r in b[pid])


@pytest.fixture(scope="module")
def reference(cluster, tmp_path_factory) -> dict:
    """The single-process run of the sweep (no shard variables)."""
    d = tmp_path_factory.mktemp("single") / "out"
    cluster.run([GAITOPT, "sweep", *FLAGS, "--out", d, "--threads", "2", "--quiet"])
    t = table(d)
    assert len(t) == POINTS
    return t


@pytest.fixture(scope="module")
def array_run(cluster, tmp_path_factory) -> Path:
    """`sbatch --array=0-3 --wait` of the sbatch script's task branch."""
    d = tmp_path_factory.mktemp("array")
    d.chmod(0o755)
    r = cluster.run(
        [
            "sbatch", "--array=0-3", "--wait", "--cpus-per-task=1",
            f"--output={d}/shard-%a.out", "--chdir", d,
            SBATCH_SCRIPT, d, "--", *FLAGS,
        ],
        timeout=900,
    )
    assert re.search(r"Submitted batch job \d+", r.stdout), r.stdout
    return d


def test_each_array_task_ran_its_own_shard(array_run):
    seen = set()
    for i in range(SHARDS):
        shard = array_run / f"shard-{i}"
        log = (array_run / f"shard-{i}.out").read_text()
        assert (shard / "sweep.json").exists(), log
        man = json.loads((shard / "sweep.json").read_text())
        # the shard came from SLURM_ARRAY_TASK_ID/COUNT, not a flag
        assert man["shard"] == {"index": i, "count": SHARDS}, log
        lo, hi = man["positions"]
        # contiguous blocks of the 12-point snake order: 3 points each
        assert (lo, hi) == (i * POINTS // SHARDS, (i + 1) * POINTS // SHARDS)
        # a batch log has no terminal: progress lines, the last at the end
        per = POINTS // SHARDS
        assert re.search(rf"sweep: {per}/{per} points, [0-9.]+ points/s, ETA 0 s", log), log
        ids = set(table(shard))
        assert len(ids) == hi - lo
        assert not ids & seen, f"shard {i} repeats {ids & seen}"
        seen |= ids
    assert len(seen) == POINTS


def test_merged_array_equals_single_process(cluster, array_run, reference):
    merged = array_run / "merged"
    shards = [array_run / f"shard-{i}" for i in range(SHARDS)]
    r = cluster.run([GAITOPT, "sweep", "merge", merged, *shards], check=False)
    assert r.returncode == 0, r.stderr
    assert f"merge: {POINTS} of {POINTS} points" in r.stdout, r.stdout
    assert "missing" not in r.stderr and "duplicate" not in r.stderr, r.stderr
    assert_same_winners(table(merged), reference)
    assert len(list((merged / "gaits").glob("p*.json"))) == POINTS


def test_merge_with_a_shard_missing_names_its_points(cluster, array_run):
    lost = sorted(table(array_run / "shard-2"))
    assert len(lost) == POINTS // SHARDS
    shards = [array_run / f"shard-{i}" for i in (0, 1, 3)]
    r = cluster.run([GAITOPT, "sweep", "merge", array_run / "partial", *shards], check=False)
    assert r.returncode == 1, r.stderr
    m = re.search(r"error: (\d+) missing point\(s\): (.*)", r.stderr)
    assert m, r.stderr
    assert int(m.group(1)) == len(lost)
    assert sorted(s.strip() for s in m.group(2).split(",")) == lost
    assert "duplicate" not in r.stderr


def test_sbatch_script_submits_array_and_dependent_merge(cluster, tmp_path, reference):
    """The script's submit mode: an array job plus an afterany merge job."""
    d = tmp_path / "sweep"
    tmp_path.chmod(0o755)
    env_extra = {"SHARDS": str(SHARDS), "CPUS": "1", "TIME": "00:30:00"}
    cluster.env.update(env_extra)
    try:
        r = cluster.run([SBATCH_SCRIPT, d, "--", *FLAGS], cwd=tmp_path)
    finally:
        for k in env_extra:
            del cluster.env[k]
    m = re.search(r"array job (\d+) \((\d+) shards\), merge job (\d+)", r.stdout)
    assert m, r.stdout
    assert int(m.group(2)) == SHARDS
    merge_job = m.group(3)
    # block until the merge job has ended: a no-op job that depends on it
    cluster.run(
        ["sbatch", "--wait", f"--dependency=afterany:{merge_job}", f"--output={tmp_path}/wait.out",
         "--wrap", "true"],
        timeout=900,
    )
    t0 = time.monotonic()
    while not (d / "merged" / "points.csv").exists() and time.monotonic() - t0 < 30:
        time.sleep(0.2)
    log = (d / "logs" / "merge.out").read_text()
    assert f"merge: {POINTS} of {POINTS} points" in log, log
    assert_same_winners(table(d / "merged"), reference)
