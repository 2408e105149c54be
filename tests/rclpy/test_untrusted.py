"""gaitopt_node against untrusted input: `~/load_library` from anyone on the
domain (allowed directory, symlinks, sizes, one load at a time, replies that
say nothing of the file system), library gaits checked like requests, the
rate limit across a library switch, start-up values, and an orderly stop.
Every test runs its own node on its own ROS_DOMAIN_ID, with its own temp
dirs; no assertion depends on timing beyond generous timeouts."""

import json
import os
import shutil
import signal
import subprocess
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from gaitopt_msgs.msg import GaitSetpoint
from gaitopt_msgs.srv import LoadLibrary

from conftest import GAITOPT_BIN, NODE_BIN, PARAMS, next_domain
from test_setpoint import ROBOT, SENSOR, load, load_client, wait

# 2 + 3 speeds around 0.9-1.25 m/s for the 0.9 m robot; the two libraries
# meet at V = 0.34
SLOW = "speed=[0.30,0.34]"
FAST = "speed=[0.34,0.38,0.42]"
SWEEP = ["--stride", "1.2", "--intervals", "24", "--starts", "1", "--structure", "s1 d s2 d"]


def sweep(out, grid):
    r = subprocess.run([str(GAITOPT_BIN), "sweep", "--grid", grid, *SWEEP, "--out", str(out), "-q"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    """Two small speed sweeps (sweep directories are libraries)."""
    d = tmp_path_factory.mktemp("sweeps")
    return {"slow": sweep(d / "slow", SLOW), "fast": sweep(d / "fast", FAST)}


def copy_into(src, dst):
    shutil.copytree(src, dst)
    return dst


def tamper_gait(d, **fields):
    """Set `fields` in every gait file of sweep directory `d`."""
    for f in (d / "gaits").iterdir():
        g = json.loads(f.read_text())
        g.update(fields)
        f.write_text(json.dumps(g))


def rss_mb(pid):
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS")


class Setpoints:
    def __init__(self, ros):
        self.msgs = []
        ros.node.create_subscription(GaitSetpoint, "/gaitopt/setpoint", self.msgs.append, SENSOR)

    def count_for(self, seconds):
        n0 = len(self.msgs)
        time.sleep(seconds)
        return len(self.msgs) - n0


def libdir_node(start_node, domain, tmp_path, extra=(), env=None):
    libs = tmp_path / "libs"
    libs.mkdir(exist_ok=True)
    node = start_node(domain, ROBOT + [f"library_dir:={libs}", *extra], env=env)
    return node, libs


def test_tiny_period_and_absurd_speed_libraries_are_refused_and_the_stream_keeps_its_rate(
        domain, start_node, ros_factory, sweeps, tmp_path):
    """A library of T = 4e-9 (which stalled the stream at 0 Hz) or V = 1e307
    is refused like a request would be; the stream started from a good
    library keeps publishing."""
    node, libs = libdir_node(start_node, domain, tmp_path)
    tiny = copy_into(sweeps["slow"], libs / "tiny")
    tamper_gait(tiny, period=4e-9, stride_length=0.3 * 4e-9)
    huge = copy_into(sweeps["slow"], libs / "huge")
    tamper_gait(huge, speed=1e307, period=1.2e-307)
    good = copy_into(sweeps["slow"], libs / "good")
    ros = ros_factory(domain)
    c = load_client(ros)
    sp = Setpoints(ros)
    r = load(c, good)
    assert r.success, r.message
    for bad in (tiny, huge):
        r = load(c, bad)
        assert not r.success, f"{bad.name}: {r.message}"
    # still streaming, from the good library (500 Hz nominal; a loaded
    # machine delivers fewer, but never none)
    assert sp.count_for(3.0) > 50, "the stream stopped"
    assert all(m.stride_period > 0.1 for m in sp.msgs[-20:])
    assert node.alive()


def test_paths_outside_library_dir_and_symlinks_out_are_refused(domain, start_node, ros_factory,
                                                                 sweeps, tmp_path):
    node, libs = libdir_node(start_node, domain, tmp_path)
    outside = copy_into(sweeps["slow"], tmp_path / "outside")
    (libs / "link").symlink_to(outside)
    ros = ros_factory(domain)
    c = load_client(ros)
    for path in (outside, libs / "link", f"{libs}/../outside"):
        r = load(c, path)
        assert not r.success and "library_dir" in r.message, (path, r.message)
    # the same library inside is fine
    r = load(c, copy_into(sweeps["slow"], libs / "inside"))
    assert r.success, r.message


def test_remote_loads_are_off_without_library_dir(domain, start_node, ros_factory, sweeps):
    start_node(domain, ROBOT)
    c = load_client(ros_factory(domain))
    r = load(c, sweeps["slow"])
    assert not r.success and "library_dir" in r.message, r.message


def test_an_oversize_file_is_refused_unread(domain, start_node, ros_factory, tmp_path):
    """A 512 MiB file (sparse: no disk used) is refused by its size against
    max_library_bytes, before any read: the node's memory does not grow."""
    node, libs = libdir_node(start_node, domain, tmp_path, ["max_library_bytes:=1048576"])
    big = libs / "big.json"
    with open(big, "wb") as f:
        f.truncate(512 << 20)
    c = load_client(ros_factory(domain))
    before = rss_mb(node.pid())
    r = load(c, big, timeout=120)
    after = rss_mb(node.pid())
    assert not r.success, r.message
    assert after - before < 64, f"RSS {before:.0f} -> {after:.0f} MB"
    assert "max_library_bytes" in node.log_path.read_text()


def test_concurrent_loads_are_answered_busy(domain, start_node, ros_factory, sweeps, tmp_path):
    """One load at a time (a test hook holds the first for 4 s)."""
    node, libs = libdir_node(start_node, domain, tmp_path,
                             env={"GAITOPT_TEST_LOAD_DELAY_MS": "4000"})
    good = copy_into(sweeps["slow"], libs / "good")
    c = load_client(ros_factory(domain))
    req = LoadLibrary.Request()
    req.path = str(good)
    first = c.call_async(req)
    node.wait_log("loading", timeout=30)
    second = wait(c.call_async(req), 30)
    assert not second.success and second.message.startswith("busy"), second.message
    r = wait(first, 60)
    assert r.success, r.message


def test_error_replies_and_diagnostics_quote_no_file_content(domain, start_node, ros_factory,
                                                              tmp_path):
    """Missing, directory, unreadable-as-library and not-JSON paths get one
    reply each, the same but for the path, quoting nothing of the file."""
    node, libs = libdir_node(start_node, domain, tmp_path)
    secret = "SECRET-7f3a"
    (libs / "notjson.json").write_text(f"{secret} {{ not json")
    (libs / "wrong.json").write_text(json.dumps({"key": secret, "format": secret}))
    (libs / "adir").mkdir()
    (libs / "adir" / "sweep.json").write_text(secret)
    ros = ros_factory(domain)
    diags = []
    ros.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    c = load_client(ros)
    replies = {}
    for name in ("missing.json", "notjson.json", "wrong.json", "adir"):
        r = load(c, libs / name)
        assert not r.success
        replies[name] = r.message.replace(str(libs / name), "PATH")
    assert secret not in "".join(replies.values()), replies
    assert len(set(replies.values())) == 1, replies
    time.sleep(1.5)  # a diagnostics round after the failures
    shown = " ".join(s.message + " ".join(kv.value for kv in s.values)
                     for a in diags for s in a.status)
    assert secret not in shown, shown
    # the operator's log has the reason
    assert "not a valid cache" in node.log_path.read_text()


def test_journal_ids_outside_the_grid_are_refused(domain, start_node, ros_factory, sweeps,
                                                  tmp_path):
    node, libs = libdir_node(start_node, domain, tmp_path)
    d = copy_into(sweeps["slow"], libs / "dotdot")
    lines = (d / "journal.jsonl").read_text().splitlines()
    rec = json.loads(lines[0])
    rec["id"] = "../../x"
    (d / "journal.jsonl").write_text("\n".join([json.dumps(rec)] + lines[1:]) + "\n")
    c = load_client(ros_factory(domain))
    r = load(c, d)
    assert not r.success, r.message
    assert "line 1" in node.log_path.read_text()


def test_a_library_switch_respects_max_accel(domain, start_node, ros_factory, sweeps, tmp_path):
    """From the slow library at its slowest (0.89 m/s) to the fast one
    (1.01-1.25 m/s): the speed moves stride by stride by at most
    max_accel_mps2 × T (before, the switch jumped straight into the new
    range), and reaches the new library."""
    max_accel = 0.05
    libs = tmp_path / "libs"
    libs.mkdir()
    slow = copy_into(sweeps["slow"], libs / "slow")
    fast = copy_into(sweeps["fast"], libs / "fast")
    node = start_node(domain, ROBOT + [f"library_dir:={libs}", f"library:={slow}",
                                       f"max_accel_mps2:={max_accel}"])
    node.wait_log("setpoint stream started", timeout=60)
    ros = ros_factory(domain)
    sp = Setpoints(ros)
    c = load_client(ros)
    deadline = time.monotonic() + 30
    while not sp.msgs:
        assert time.monotonic() < deadline, "no setpoints"
        time.sleep(0.05)
    r = load(c, fast)
    assert r.success, r.message
    lo = r.min_speed
    deadline = time.monotonic() + 90
    while not (sp.msgs and sp.msgs[-1].actual_speed >= lo - 1e-9):
        assert time.monotonic() < deadline, f"never reached {lo} m/s: {sp.msgs[-1].actual_speed}"
        time.sleep(0.1)
    time.sleep(1.5)
    strides = {}
    for m in list(sp.msgs):
        strides.setdefault(m.stride_index, (m.actual_speed, m.stride_period))
    idx = sorted(strides)
    steps = [(strides[a], strides[b]) for a, b in zip(idx, idx[1:]) if b == a + 1]
    assert steps, "no stride boundary seen"
    for (v0, t0), (v1, _) in steps:
        assert abs(v1 - v0) <= max_accel * t0 + 1e-6, f"{v0} -> {v1} m/s after a {t0} s stride"


@pytest.mark.parametrize("param,name", [
    ("rate_hz:=1e-21", "rate_hz"),
    ("model:=bogus", "model"),
    ("intervals:=3", "intervals"),
    ("starts:=0", "starts"),
    ("speed:=-1", "speed"),
    ("speed:=.nan", "speed"),
    ("options:=intervals = 5000", "options"),
    ("time_limit_s:=1e-9", "time_limit_s"),
])
def test_bad_start_up_values_exit_2_naming_the_parameter(param, name, tmp_path):
    env = dict(os.environ, ROS_DOMAIN_ID=str(next_domain()), GAITOPT_LOOPBACK_ONLY="1")
    try:
        r = subprocess.run([str(NODE_BIN), "--ros-args", "--params-file", str(PARAMS), "-p", param],
                           capture_output=True, text=True, timeout=60, env=env)
    except subprocess.TimeoutExpired:
        raise AssertionError(f"{param}: the node started (it ran for 60 s)")
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert f"`{name}`" in r.stderr, r.stderr


def test_a_deeply_nested_params_file_is_refused_at_once(tmp_path):
    f = tmp_path / "deep.yaml"
    f.write_text("/**:\n  ros__parameters:\n    x: " + "[" * 100_000 + "\n")
    env = dict(os.environ, ROS_DOMAIN_ID=str(next_domain()), GAITOPT_LOOPBACK_ONLY="1")
    r = subprocess.run([str(NODE_BIN), "--ros-args", "--params-file", str(f)],
                       capture_output=True, text=True, timeout=60, env=env)
    assert r.returncode == 2 and "deep.yaml" in r.stderr, r.stderr


def test_sigterm_during_a_load_answers_the_caller(domain, start_node, ros_factory, sweeps,
                                                  tmp_path):
    node, libs = libdir_node(start_node, domain, tmp_path,
                             env={"GAITOPT_TEST_LOAD_DELAY_MS": "60000"})
    good = copy_into(sweeps["slow"], libs / "good")
    c = load_client(ros_factory(domain))
    req = LoadLibrary.Request()
    req.path = str(good)
    fut = c.call_async(req)
    node.wait_log("loading", timeout=30)
    node.proc.send_signal(signal.SIGTERM)
    r = wait(fut, 30)
    assert not r.success and "shutting down" in r.message, r.message
    assert node.proc.wait(timeout=30) == 0
    node.expected_exit = True


def test_a_normal_stop_logs_no_error(domain, start_node, ros_factory, sweeps, tmp_path):
    libs = tmp_path / "libs"
    libs.mkdir()
    slow = copy_into(sweeps["slow"], libs / "slow")
    node = start_node(domain, ROBOT + [f"library_dir:={libs}", f"library:={slow}"])
    node.wait_log("setpoint stream started", timeout=60)
    c = load_client(ros_factory(domain))
    assert load(c, slow).success
    node.proc.send_signal(signal.SIGTERM)
    assert node.proc.wait(timeout=30) == 0
    node.expected_exit = True
    log = node.log_path.read_text()
    errors = [line for line in log.splitlines() if " ERROR " in line]
    assert not errors, "\n".join(errors[:5])
