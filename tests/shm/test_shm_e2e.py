"""End-to-end tests of the iceoryx2 shared-memory output, driving
the real release binaries: `gaitopt solve --publish-shm`, the Rust examples
and tools/shm_consumer.py."""

from __future__ import annotations

import gc
import json
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest

import shm_consumer as pyc
from conftest import (
    FIG4A,
    GAITOPT,
    IOX2_PREFIX,
    IOX2_ROOT,
    PY_CONSUMER,
    ROOT,
    RUST_CONSUMER,
    RUST_PUBLISHER,
    iceoryx2_files,
    run,
)

PY = sys.executable
BASE_FIELDS = pyc.SAMPLE_FIELDS[:9]


def publisher_args(service, *extra, linger="inf"):
    return [GAITOPT, "solve", *FIG4A, "--publish-shm", "--shm-service", service, "--linger", linger, *extra]


def py_consume(service, *extra, timeout=20.0) -> list[dict]:
    r = run([PY, PY_CONSUMER, "--service", service, "--json", "--timeout", str(timeout), *extra],
            timeout=timeout + 30)
    assert r.returncode == 0, f"rc={r.returncode} stderr={r.stderr}"
    return [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]


def warm_up(service):
    """One complete publish run, so iceoryx2's global files exist before a baseline count."""
    r = run(publisher_args(service, linger="0"))
    assert r.returncode == 0, r.stderr


def test_the_suite_runs_under_its_own_iceoryx2_root(service, procs):
    """Every party uses this session's root and prefix, none the machine's."""
    pub = procs(publisher_args(service))
    pub.wait_line("published gait #1")
    [g] = py_consume(service, "--count", "1")
    assert g["sequence"] == 1
    files = iceoryx2_files()
    assert files["tmp"] > 0 and files["shm"] > 0, (files, IOX2_ROOT, IOX2_PREFIX)
    # (the consumer found the service, so it used the same root as gaitopt)
    pub.signal(signal.SIGTERM)
    assert pub.wait() == 0


def wait_for_files(expected: dict, pub, timeout: float = 5.0) -> None:
    """Wait until this session's iceoryx2 file counts are `expected` again."""
    end = time.monotonic() + timeout
    while (got := iceoryx2_files()) != expected:
        assert pub.p.poll() is None, pub.stderr
        assert time.monotonic() < end, f"files {got}, expected {expected}: a departed consumer's resources stay"
        time.sleep(0.02)


def test_python_consumer_decodes_fig4a_bit_exactly(service, procs, tmp_path):
    out = tmp_path / "gait.json"
    pub = procs(publisher_args(service, "--json", out))
    pub.wait_line("published gait #1")
    [g] = py_consume(service, "--count", "1", "--full")
    doc = json.loads(out.read_text())

    # header, exactly (== on float64)
    assert g["layout_version"] == pyc.LAYOUT_VERSION
    assert g["sequence"] == 1
    assert g["positive_work"] == doc["positive_work"]
    assert g["negative_work"] == doc["negative_work"]
    assert g["cost"] == doc["cost"]
    assert g["cost_of_transport"] == doc["cost_of_transport"]
    assert g["speed"] == doc["speed"] == 0.39
    assert g["stride_length"] == doc["stride_length"] == 1.36
    assert g["period"] == doc["period"]
    assert g["structure"] == doc["structure"] == "s1 d s2 d"
    assert g["structure_code"] == 2
    assert g["model"] == doc["model"] and g["model_code"] == 1
    assert g["cost_model"] == doc["cost_model"] and g["cost_code"] == 1
    assert g["status"] == doc["status"]
    assert g["foot_positions"] == doc["foot_positions"]
    assert g["peak_leg_force"] == doc["peak_leg_force"]
    assert g["symmetric"] == doc["symmetric"]
    assert g["phases"] == [
        {"kind": p["kind"], "kind_code": {"s1": 1, "s2": 2, "d": 3, "f": 4}[p["kind"]],
         "start": p["start"], "duration": p["duration"]}
        for p in doc["phases"]
    ]
    samples = doc["samples"]
    n = len(samples["t"])
    assert g["sample_count"] == n == 2 * 61 + 2 * 16  # 60 intervals per stance, 15 per double stance
    # first and last sample of every array, and every sample in between
    for name in BASE_FIELDS:
        a = g["arrays"][name]
        assert a["first"] == samples[name][0], name
        assert a["last"] == samples[name][-1], name
        assert a["values"] == samples[name], name
    # telescoping model: knee arrays are zeros and flagged absent
    assert g["knee_data"] is False
    for name in pyc.KNEE_FIELDS:
        assert name not in samples
        assert g["arrays"][name]["values"] == [0.0] * n

    # the Rust consumer example sees the same gait
    r = run([RUST_CONSUMER, "--service", service, "--count", "1", "--timeout", "20"])
    assert r.returncode == 0, r.stderr
    wp = float(re.search(r"W\+=(\S+)", r.stdout).group(1))
    assert wp == doc["positive_work"]
    assert f"samples={n}" in r.stdout and 'structure="s1 d s2 d"' in r.stdout

    pub.signal(signal.SIGTERM)
    assert pub.wait() == 0


def test_a_late_consumer_gets_the_latest_gait(service, procs, tmp_path):
    out = tmp_path / "gait.json"
    pub = procs(publisher_args(service, "--json", out, linger="30"))
    pub.wait_line("published gait #1")
    t_published = time.monotonic()
    time.sleep(2.0)
    [g] = py_consume(service, "--count", "1")
    assert time.monotonic() - t_published >= 2.0
    doc = json.loads(out.read_text())
    assert g["sequence"] == 1
    assert g["positive_work"] == doc["positive_work"]
    assert g["arrays"]["x"]["last"] == doc["samples"]["x"][-1]
    pub.signal(signal.SIGINT)
    assert pub.wait() == 0


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_shuts_the_publisher_down_cleanly(service, procs, sig):
    warm_up(service + "/warm")
    before = iceoryx2_files()
    pub = procs(publisher_args(service))
    pub.wait_line("published gait #1")
    assert iceoryx2_files() != before  # the service exists
    t = time.monotonic()
    pub.signal(sig)
    assert pub.wait(timeout=10) == 0, pub.stderr
    assert time.monotonic() - t < 2.0
    assert any("terminated by signal" in line for line in pub.lines)
    assert iceoryx2_files() == before, "a clean shutdown removes everything"


def test_crash_recovery_and_no_stale_resources_across_5_kills(service, procs):
    warm_up(service + "/warm")
    before = iceoryx2_files()
    after_kill = []
    last_stamp = 0
    for cycle in range(5):
        pub = procs(publisher_args(service))
        pub.wait_line("published gait #1")
        idle = iceoryx2_files()
        [g] = py_consume(service, "--count", "1")
        assert g["sequence"] == 1
        assert g["stamp_ns"] > last_stamp, "a fresh consumer gets the new gait"
        last_stamp = g["stamp_ns"]
        # the consumer's connection segment is removed by the publisher's next
        # connection update (every 50 ms); kill only after it, so that every
        # cycle dies in the same state (killing earlier left 3 or 4 segments
        # at random: a flake once seen)
        wait_for_files(idle, pub)
        pub.signal(signal.SIGKILL)
        assert pub.wait() == -signal.SIGKILL
        after_kill.append(iceoryx2_files())
    # the stale files of one dead publisher are removed by the next start: no growth
    assert all(c == after_kill[0] for c in after_kill), after_kill
    # a last clean run removes the last dead publisher's files, and its own
    r = run(publisher_args(service, linger="0"))
    assert r.returncode == 0, r.stderr
    after = iceoryx2_files()
    print(f"iceoryx2 files: baseline {before}, after each SIGKILL {after_kill[0]}, after cleanup {after}")
    assert after == before, (before, after_kill, after)


def test_a_killed_consumer_disturbs_neither_publisher_nor_other_consumers(service, procs):
    pub = procs([RUST_PUBLISHER, "--service", service, "--count", "150", "--period-ms", "20"])
    pub.wait_line("published #1")
    victim_py = procs([PY, PY_CONSUMER, "--service", service])
    victim_rs = procs([RUST_CONSUMER, "--service", service])
    survivor = procs([PY, PY_CONSUMER, "--service", service])
    victim_py.wait_line("gait #", timeout=20)
    victim_rs.wait_line("gait #", timeout=20)
    survivor.wait_line("gait #", timeout=20)
    time.sleep(0.3)  # mid-stream
    victim_py.signal(signal.SIGKILL)
    victim_rs.signal(signal.SIGKILL)
    killed_at = int(re.search(r"#(\d+)", pub.lines[-1]).group(1))
    assert killed_at < 140, "the kill happened mid-stream"
    # a consumer started after the crash works too (and cleans the dead nodes)
    late = run([RUST_CONSUMER, "--service", service, "--count", "2", "--timeout", "20"])
    assert late.returncode == 0, late.stderr
    assert pub.wait(timeout=60) == 0, pub.stderr
    assert pub.lines[-1] == "done: 150 gaits"
    survivor.wait_line("gait #150", timeout=20)
    seqs = [int(re.search(r"#(\d+)", line).group(1)) for line in survivor.lines if line.startswith("gait #")]
    assert seqs == sorted(seqs) and seqs[-1] == 150
    # the survivor kept receiving after the kill: with buffer 4, a 20 ms period
    # and 5 ms polling it loses a gait only if it stalls > 80 ms (a loaded CI
    # machine), so allow a few losses but no gap in service
    after = [s for s in seqs if s > killed_at]
    expected = list(range(killed_at + 1, 151))
    assert len(after) >= 0.9 * len(expected), (killed_at, after)


def test_incompatible_settings_are_a_clear_error(service):
    import iceoryx2 as iox2

    node = iox2.NodeBuilder.new().create(iox2.ServiceType.Ipc)
    svc = (
        node.service_builder(iox2.ServiceName.new(service))
        .publish_subscribe(pyc.GaitMessage)
        .history_size(0)
        .subscriber_max_buffer_size(1)
        .create()
    )
    try:
        r = run(publisher_args(service, linger="0"))
        assert r.returncode == 3, (r.returncode, r.stderr)
        assert "incompatible" in r.stderr and "history_size = 1" in r.stderr, r.stderr
        assert "panicked" not in r.stderr
    finally:
        del svc, node  # the bindings release on drop
        gc.collect()


def test_too_many_samples_are_refused_before_solving():
    t = time.monotonic()
    r = run([GAITOPT, "solve", "--publish-shm", "--intervals", "2000", "--structure", "s1 d s2 d"])
    assert r.returncode == 2, r.stderr
    assert "5004 samples" in r.stderr and "4096" in r.stderr, r.stderr
    assert time.monotonic() - t < 5


def test_bad_shm_flags_are_bad_input():
    for args, word in [
        (["--publish-shm", "--linger", "-1"], "linger"),
        (["--publish-shm", "--linger", "NaN"], "linger"),
        (["--publish-shm", "--shm-service", ""], "service name"),
        (["--shm-service", "x"], "--publish-shm"),
    ]:
        r = run([GAITOPT, "solve", *FIG4A, *args])
        assert r.returncode == 2, (args, r.stderr)
        assert word in r.stderr, (args, r.stderr)
        assert "panicked" not in r.stderr


def test_the_c_header_matches_the_ctypes_layout(tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    header = [f for f, _ in pyc.GaitHeader._fields_]
    lines = [
        '#include <stdio.h>',
        f'#include "{ROOT / "docs" / "gaitopt_shm.h"}"',
        "int main(void) {",
        'printf("size %zu\\n", sizeof(gaitopt_gait_message));',
        'printf("type %s\\n", GAITOPT_SHM_TYPE_NAME);',
    ]
    lines += [f'printf("header.{f} %zu\\n", offsetof(gaitopt_gait_header, {f}));' for f in header]
    lines += [f'printf("{f} %zu\\n", offsetof(gaitopt_gait_message, {f}));' for f in pyc.SAMPLE_FIELDS]
    lines += ["return 0; }"]
    src = tmp_path / "layout.c"
    src.write_text("\n".join(lines))
    exe = tmp_path / "layout"
    subprocess.run([cc, "-std=c11", "-Wall", "-Werror", "-o", exe, src], check=True)
    got = dict(line.split(" ", 1) for line in subprocess.check_output([exe], text=True).splitlines())
    assert int(got["size"]) == pyc.ctypes.sizeof(pyc.GaitMessage)
    assert got["type"] == pyc.GaitMessage.type_name() == pyc.TYPE_NAME
    for f in header:
        assert int(got[f"header.{f}"]) == getattr(pyc.GaitHeader, f).offset, f
    for f in pyc.SAMPLE_FIELDS:
        assert int(got[f]) == getattr(pyc.GaitMessage, f).offset, f


def test_setpoint_c_header_matches_ctypes(tmp_path):
    """docs/gaitopt_shm.h's setpoint structs == tools/shm_setpoint.py's ctypes
    mirror, field by field (the Rust side is pinned by the unit test
    shm::setpoint::tests::setpoint_layout_matches_the_documented_one)."""
    import shm_setpoint as sps

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    leg = [f for f, _ in sps.SetpointLeg._fields_]
    msg = [f for f, _ in sps.SetpointMessage._fields_]
    lines = [
        "#include <stdio.h>",
        f'#include "{ROOT / "docs" / "gaitopt_shm.h"}"',
        "int main(void) {",
        'printf("size %zu\\n", sizeof(gaitopt_setpoint_message));',
        'printf("type %s\\n", GAITOPT_SETPOINT_TYPE_NAME);',
        'printf("buffer %d\\n", GAITOPT_SETPOINT_SUBSCRIBER_MAX_BUFFER_SIZE);',
    ]
    lines += [f'printf("leg.{f} %zu\\n", offsetof(gaitopt_setpoint_leg, {f}));' for f in leg]
    lines += [f'printf("{f} %zu\\n", offsetof(gaitopt_setpoint_message, {f}));' for f in msg]
    lines += ["return 0; }"]
    src = tmp_path / "setpoint_layout.c"
    src.write_text("\n".join(lines))
    exe = tmp_path / "setpoint_layout"
    subprocess.run([cc, "-std=c11", "-Wall", "-Werror", "-o", exe, src], check=True)
    got = dict(line.split(" ", 1) for line in subprocess.check_output([exe], text=True).splitlines())
    assert int(got["size"]) == sps.ctypes.sizeof(sps.SetpointMessage) == 336
    assert got["type"] == sps.SetpointMessage.type_name() == sps.TYPE_NAME
    assert int(got["buffer"]) == sps.SUBSCRIBER_MAX_BUFFER_SIZE
    for f in leg:
        assert int(got[f"leg.{f}"]) == getattr(sps.SetpointLeg, f).offset, f
    for f in msg:
        assert int(got[f]) == getattr(sps.SetpointMessage, f).offset, f
