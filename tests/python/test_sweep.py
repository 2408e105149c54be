"""gaitopt.sweep: its DataFrame against points.parquet, and a sweep that
Ctrl-C interrupts, then resumed, against an uninterrupted one."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any, List

import pandas as pd
import pyarrow.parquet as pq
import pytest

import gaitopt
from conftest import python_env, run_cli

#: A small map: 2 speeds × 2 strides, the walk and the run, few intervals.
GRID = {"speed": [0.4, 0.9], "stride_length": "0.9:1.5:2"}
BASE = {"intervals": 16, "starts": 1}
STRUCTURES = ["s1 d s2 d", "s1 f s2 f"]


def cells(series: pd.Series) -> List[Any]:
    """A column as plain values, None where missing."""
    return [None if v is None or v is pd.NA or (isinstance(v, float) and math.isnan(v)) else v
            for v in series.astype(object).tolist()]


def assert_frames_equal(a: pd.DataFrame, b: pd.DataFrame, skip=("time_s",), tol=1e-12) -> None:
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b)
    for col in a.columns:
        if col in skip:
            continue
        for i, (x, y) in enumerate(zip(cells(a[col]), cells(b[col]))):
            if isinstance(x, float) and isinstance(y, float):
                assert abs(x - y) <= tol * max(1.0, abs(x)), (col, i, x, y)
            else:
                assert x == y, (col, i, x, y)


def test_sweep_frame_equals_points_parquet(cli: Path, tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    df = gaitopt.sweep(GRID, structures=STRUCTURES, out=out, progress=False, **BASE)
    table = pq.read_table(out / "points.parquet")
    assert list(df.columns) == table.column_names
    assert len(df) == table.num_rows == 2 * 2 * 2
    for name in table.column_names:
        assert cells(df[name]) == table.column(name).to_pylist(), name
    assert str(df["iterations"].dtype) == "UInt64" and str(df["winner"].dtype) == "boolean"
    assert (out / "sweep.json").is_file() and (out / "gaits").is_dir()
    # the same sweep from the CLI: the same table, times aside
    run_cli("sweep", "--out", str(tmp_path / "cli"), "--grid", "speed=[0.4,0.9]",
            "--grid", "stride_length=0.9:1.5:2", "--structures", ",".join(STRUCTURES),
            "--intervals", "16", "--starts", "1", "--quiet")
    ref = pq.read_table(tmp_path / "cli" / "points.parquet").to_pandas()
    assert_frames_equal(df, ref.astype(df.dtypes.to_dict()))


def test_sweep_without_out_leaves_nothing(tmp_path: Path) -> None:
    df = gaitopt.sweep({"speed": [0.4]}, structures="s1 d s2 d", progress=False, **BASE)
    assert len(df) == 1 and df["winner"].all()
    assert not list(tmp_path.glob("gaitopt-sweep-*"))  # the temporary directory is gone


def test_sweep_bad_axis_and_existing_dir(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="speeed"):
        gaitopt.sweep({"speeed": [0.4]}, progress=False, **BASE)
    with pytest.raises(ValueError, match="speed"):
        gaitopt.sweep({"speed": "0.4:0.9"}, progress=False, **BASE)
    with pytest.raises(ValueError, match="intervals"):
        gaitopt.sweep({"speed": [0.4]}, intervals=2, progress=False)
    out = tmp_path / "s"
    gaitopt.sweep({"speed": [0.4]}, structures="s1 d s2 d", out=out, progress=False, **BASE)
    with pytest.raises(ValueError, match="resume=True"):
        gaitopt.sweep({"speed": [0.4]}, structures="s1 d s2 d", out=out, progress=False, **BASE)


#: A sweep slow enough to interrupt: 12 points in one continuation block,
#: one thread, so points finish one by one (about 75 ms each), and each
#: warm-starts from the one before, across the interrupt too.
LONG_GRID = {"speed": [round(0.3 + 0.06 * i, 2) for i in range(12)]}
LONG = {"intervals": 40, "starts": 1, "stride_length": 1.2, "threads": 1,
        "structures": "s1 d s2 d"}

SCRIPT = """
import sys, time, gaitopt
try:
    gaitopt.sweep({grid!r}, out=sys.argv[1], progress=False, **{long!r})
except KeyboardInterrupt:
    print(f"KeyboardInterrupt {{time.monotonic()!r}}", flush=True)
    sys.exit(130)
print("finished", flush=True)
"""


def test_interrupted_sweep_resumes_to_the_uninterrupted_result(tmp_path: Path) -> None:
    out = tmp_path / "interrupted"
    script = textwrap.dedent(SCRIPT.format(grid=LONG_GRID, long=LONG))
    p = subprocess.Popen([sys.executable, "-c", script, str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=python_env())
    journal = out / "journal.jsonl"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and p.poll() is None:
        if journal.is_file() and journal.read_text().count("\n") >= 2:
            break
        time.sleep(0.01)
    assert p.poll() is None, f"the sweep ended before the interrupt: {p.communicate()}"
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=120)
    assert p.returncode == 130 and "KeyboardInterrupt" in stdout, (p.returncode, stdout, stderr)
    latency = float(stdout.split("KeyboardInterrupt ", 1)[1].split()[0]) - sent
    print(f"\nKeyboardInterrupt latency in a sweep: {1e3 * latency:.1f} ms")
    assert latency < 1.0, latency
    done = journal.read_text().count("\n")
    assert 2 <= done < len(LONG_GRID["speed"]), done
    # the tables hold the journaled points, and the plan is there to resume
    assert len(pq.read_table(out / "points.parquet")) == done
    assert (out / "sweep.json").is_file()
    resumed = gaitopt.sweep(LONG_GRID, out=out, resume=True, progress=False, **LONG)
    whole = gaitopt.sweep(LONG_GRID, progress=False, **LONG)
    assert len(resumed) == len(LONG_GRID["speed"])
    # bit for bit, `warm` included: a resumed point warm-starts from the seed
    # the interrupted run kept, exactly as the uninterrupted run's does
    assert_frames_equal(resumed, whole, skip=("time_s",), tol=0.0)
