"""End-to-end tests of the robot setpoint stream of gaitopt_node:
~/setpoint, ~/cmd_vel, ~/load_library, /diagnostics, the SI knee
JointTrajectory and the shared-memory setpoints, with a real rclpy client
on loopback, every test on its own ROS domain.

The gait library is built once per module by a node from `library_speeds`
(a few speeds, 24 intervals: seconds) and written to a cache file in the
module's temp dir; the other tests load that file (`library:=FILE`)."""

import gc
import json
import shutil
import math
import subprocess
import sys
import time
import uuid

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from gaitopt_msgs.msg import GaitSetpoint
from gaitopt_msgs.srv import LoadLibrary, OptimizeGait
from geometry_msgs.msg import Twist
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from trajectory_msgs.msg import JointTrajectory

from conftest import NODE_BIN, PARAMS, ROOT, NodeProcess, next_domain

sys.path.insert(0, str(ROOT / "tools"))

L, M, G = 0.9, 30.0, 9.81  # the robot: 0.9 m legs, 30 kg
MG, MGL, TS = M * G, M * G * L, math.sqrt(L / G)
# A small walking library: 4 speeds over 0.4-1.1 m/s (the continuity
# sequence 0.5 -> 1.0 -> 0.7 m/s lies inside), D = 2.5 V^0.6 (the default law).
FAST = ["structure:=s1 d s2 d", "intervals:=24", "starts:=1"]
ROBOT = [f"leg_length_m:={L}", f"body_mass_kg:={M}"]
SPEEDS = "library_speeds:=[0.4, 1.1, 4]"
LATCHED = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# best effort as the node's sensor QoS; a deep reader queue, so that a busy
# Python executor (the test machine is loaded) does not overwrite samples
# before its callback runs: losses here would be the test's, not the node's
SENSOR = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                    reliability=ReliabilityPolicy.BEST_EFFORT,
                    durability=DurabilityPolicy.VOLATILE)


def wait(fut, timeout):
    t0 = time.monotonic()
    while not fut.done():
        if time.monotonic() - t0 > timeout:
            raise TimeoutError(f"no answer within {timeout} s")
        time.sleep(0.0005)
    return fut.result()


@pytest.fixture(autouse=True)
def no_gc_pauses():
    """The setpoint tests hold tens of thousands of received messages; a
    full garbage collection over them pauses the receiving executor for
    hundreds of milliseconds, and the best-effort reader then loses samples
    (measured: 0.3–0.8 s stalls and whole strides with gaps). Collection is
    off while a test receives and runs once afterwards."""
    gc.disable()
    try:
        yield
    finally:
        gc.enable()
        gc.collect()


def wait_for(cond, timeout, what):
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout, f"{what} within {timeout} s"
        time.sleep(0.05)


def stamp_s(m):
    return m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec


@pytest.fixture(scope="module")
def library_cache(tmp_path_factory):
    """A library cache file built by a node from library_speeds."""
    return build_library(tmp_path_factory, "walk-0.9m", FAST + [SPEEDS])


def build_library(tmp_path_factory, name, args):
    """The cache file of the library a node builds with `args`, in a temp
    dir of its own (on a domain of its own)."""
    d = tmp_path_factory.mktemp(name)
    cache = d / f"{name}.json"
    n = NodeProcess(next_domain(), ROBOT + args + [f"library_cache:={cache}"],
                    log=d / "build.log")
    try:
        n.wait_log("setpoint stream started", timeout=600)
        assert cache.is_file(), n.log_path.read_text()[-3000:]
    finally:
        n.stop()
    return cache


def load_client(ros):
    c = ros.node.create_client(LoadLibrary, "/gaitopt/load_library")
    assert c.wait_for_service(timeout_sec=20), "load_library not available"
    return c


def load(c, path, timeout=60):
    r = LoadLibrary.Request()
    r.path = str(path)
    return wait(c.call_async(r), timeout)


class Collector:
    def __init__(self, ros, topic="/gaitopt/setpoint", qos=SENSOR):
        self.msgs = []
        self.arrivals = []
        self.boundaries = 0
        ros.node.create_subscription(GaitSetpoint, topic, self._cb, qos)

    def _cb(self, m):
        self.arrivals.append(time.monotonic())
        # stride boundaries counted here, so waiting on them costs the
        # executor threads no GIL time (a wait that rescans every message
        # each poll starves them, and the DDS reader then drops samples)
        if self.msgs and m.stride_index != self.msgs[-1].stride_index:
            self.boundaries += 1
        self.msgs.append(m)


def command(pub, v):
    t = Twist()
    t.linear.x = float(v)
    pub.publish(t)


def strides(msgs):
    """Complete strides: lists of consecutive messages of one stride_index,
    without the first and last (partial) stride."""
    out, cur = [], []
    for m in msgs:
        if cur and m.stride_index != cur[-1].stride_index:
            out.append(cur)
            cur = []
        cur.append(m)
    return out[1:]


def test_units_mean_vertical_force_and_stride_period(domain, start_node, ros_factory, library_cache):
    """0.9 m, 30 kg: over a steady stride the mean vertical ground force is
    m g (periodic gait: no net vertical momentum change, eq. 2.1) and the
    stride lasts D/V seconds."""
    node = start_node(domain, ROBOT + [f"library:={library_cache}", "rate_hz:=500",
                                       "initial_speed_mps:=0.8"])
    ros = ros_factory(domain)
    col = Collector(ros)
    node.wait_log("setpoint stream started")
    # ~/setpoint is best effort (sensor-data QoS): a sample may be lost on
    # the way, which the QoS allows, and under load a tick may be late (the
    # stream then advances by the measured dt). The check is of the stream,
    # so it uses the first stride received whole, with at most 20 strides
    # to find one (under a load of 5 on 2 cores 8 were once not enough):
    # its largest phase gap at most 5 samples' worth, and any gap
    # over 1.5 samples inside one single stance. In single stance the force
    # is smooth (≲ 1.5 m g, slowly varying), so such a gap moves the
    # trapezoid by far less than the tolerance; around double support the
    # force is near-impulsive (up to 6 m g within ~10 ms at 24 intervals),
    # and a 5-sample gap there put the mean 0.65 % low under load.
    def single_stance_leg(m):
        on = [i for i, leg in enumerate(m.legs) if leg.contact]
        return on[0] if len(on) == 1 else None

    def whole(s):
        step = 1.0 / (500 * s[0].stride_period)
        if not (s[0].phase < 5 * step and s[-1].phase > 1 - 5 * step):
            return False
        for a, b in zip(s, s[1:]):
            gap = b.phase - a.phase
            if gap > 5 * step:
                return False
            if gap > 1.5 * step and (single_stance_leg(a) is None
                                     or single_stance_leg(a) != single_stance_leg(b)):
                return False
        return True

    full = None
    for k in range(3, 23):
        wait_for(lambda: col.boundaries >= k, 30, f"{k} stride boundaries")
        got = strides(list(col.msgs))
        full = next((s for s in got[:-1] if whole(s)), None)
        if full is not None:
            break
    assert full is not None, f"no stride of {len(got)} received whole"
    s2 = got[got.index(full) + 1]
    # the phase-weighted mean (trapezoid over the received samples, closed
    # at phase 0 and 1 by the neighbours): independent of arrival timing.
    # 0.5 %: the tolerance; a gap of a few samples in single stance
    # changes the quadrature by far less at 500 Hz over a ~1.3 s stride.
    ph = [m.phase for m in full]
    fz = [m.legs[0].force.z + m.legs[1].force.z for m in full]
    integral = sum(0.5 * (fz[i] + fz[i + 1]) * (ph[i + 1] - ph[i]) for i in range(len(ph) - 1))
    span = ph[-1] - ph[0]
    assert span > 0.99, span
    mean = integral / span
    print(f"units: mean vertical force {mean:.3f} N vs m g {MG:.3f} N ({100 * (mean / MG - 1):+.4f} %)")
    assert abs(mean - MG) < 0.005 * MG, (mean, MG)
    # no horizontal force on average either (steady speed)
    fx = [m.legs[0].force.x + m.legs[1].force.x for m in full]
    mean_x = sum(0.5 * (fx[i] + fx[i + 1]) * (ph[i + 1] - ph[i]) for i in range(len(ph) - 1)) / span
    assert abs(mean_x) < 0.005 * MG, mean_x
    m = full[0]
    assert m.header.frame_id == "odom"
    assert math.isclose(m.actual_speed, 0.8, rel_tol=1e-9), m.actual_speed
    # T = D / V in SI
    assert math.isclose(m.stride_period, m.stride_length / m.actual_speed, rel_tol=1e-9)
    # ... and the stream really takes T per stride: the stamps of two
    # successive stride starts are T apart, to within two sample periods
    # (the boundary falls between samples) plus 1 % of scheduling noise
    t_start = [stamp_s(s[0]) - s[0].phase * m.stride_period for s in (full, s2)]
    assert abs((t_start[1] - t_start[0]) - m.stride_period) < 2 / 500 + 0.01 * m.stride_period
    # z up: the body is above the ground at leg-length scale
    assert 0.5 * L < m.com_position.z < 1.1 * L
    assert all(m.com_position.y == 0.0 for m in full)


def test_knee_joint_trajectory_in_si_over_strides(domain, start_node, ros_factory):
    """Kneed ∫M² (force-power, β = 2): the knee JointTrajectory spans
    `strides` strides of (D/V)·√(l/g) s, efforts = non-dim moment × m g l."""
    start_node(domain, ROBOT + ["strides:=3"])
    ros = ros_factory(domain)
    got = []
    ros.node.create_subscription(JointTrajectory, "/gaitopt/knee_joint_trajectory", got.append, LATCHED)
    c = ros.node.create_client(OptimizeGait, "/gaitopt/optimize_gait")
    assert c.wait_for_service(timeout_sec=20)
    r = OptimizeGait.Request()
    r.model, r.cost, r.options = "kneed", "force-power", "beta = 2"
    r.speed, r.stride_length, r.intervals, r.starts, r.structure = 0.39, 1.36, 60, 1, "s1 d s2 d"
    resp = wait(c.call_async(r), 300)
    assert resp.success, resp.message
    wait_for(lambda: got, 10, "a knee JointTrajectory")
    jt, t = got[-1], resp.trajectory
    n = len(t.t)
    assert list(jt.joint_names) == ["left_knee", "right_knee"]
    assert len(jt.points) == 3 * n - 2, (len(jt.points), n)  # shared boundaries once
    ns = [p.time_from_start.sec * 10**9 + p.time_from_start.nanosec for p in jt.points]
    assert all(b > a for a, b in zip(ns, ns[1:]))
    # 3 strides of T = D/V non-dimensional time units of √(l/g) s; 1 ns rounding
    assert abs(ns[-1] - round(3 * (t.stride_length / t.speed) * TS * 1e9)) <= 1
    for i in (0, n // 3, n - 1):
        p = jt.points[i]
        assert p.positions[0] == t.knee_angle_1[i] and p.positions[1] == t.knee_angle_2[i]
        assert math.isclose(p.effort[0], t.knee_moment_1[i] * MGL, rel_tol=1e-12, abs_tol=1e-12)
        assert math.isclose(p.effort[1], t.knee_moment_2[i] * MGL, rel_tol=1e-12, abs_tol=1e-12)
        assert len(p.velocities) == 2
    # stride 2 repeats stride 1 shifted by T
    p, q = jt.points[1], jt.points[n]
    assert p.positions == q.positions and p.effort == q.effort
    assert abs((ns[n] - ns[1]) - round(t.stride_length / t.speed * TS * 1e9)) <= 2
    assert max(abs(e) for p in jt.points for e in p.effort) > 0.01 * MGL  # N·m, not non-dim


def test_continuity_under_speed_steps(domain, start_node, ros_factory, library_cache):
    """cmd_vel 0.5 -> 1.0 -> 0.7 m/s: position continuous, velocity
    continuous up to the reported acceleration, speed changed only at
    boundaries and by at most max_accel·T, stride index +1 per boundary,
    gait class changes only there."""
    a_max = 0.3
    node = start_node(domain, ROBOT + [f"library:={library_cache}", "rate_hz:=500",
                                       f"max_accel_mps2:={a_max}", "initial_speed_mps:=0.5"])
    ros = ros_factory(domain)
    col = Collector(ros)
    pub = ros.node.create_publisher(Twist, "/gaitopt/cmd_vel", 10)
    node.wait_log("setpoint stream started")
    wait_for(lambda: ros.node.count_subscribers("/gaitopt/cmd_vel") > 0, 10, "cmd_vel matched")
    time.sleep(2.0)
    command(pub, 1.0)
    wait_for(lambda: col.msgs and abs(col.msgs[-1].actual_speed - 1.0) < 1e-9, 40, "1.0 m/s reached")
    time.sleep(1.0)
    command(pub, 0.7)
    wait_for(lambda: abs(col.msgs[-1].actual_speed - 0.7) < 1e-9, 40, "0.7 m/s reached")
    # 0.7 m/s is no library speed: its gait is solved in the background,
    # and played from a stride boundary once ready (a blend until then)
    wait_for(lambda: col.msgs[-1].source == "solved", 40, "a solved stride at 0.7 m/s")
    time.sleep(1.0)
    ms = list(col.msgs)
    assert {m.source for m in ms} <= {"library", "solved", "blend", "transition"}, {m.source for m in ms}
    # the stride now playing is the solved one at 0.7 m/s
    tail = [m for m in ms if m.stride_index == ms[-1].stride_index]
    assert all(m.source == "solved" and abs(m.actual_speed - 0.7) < 1e-9 for m in tail), \
        sorted({(m.stride_index, m.source, m.actual_speed) for m in ms})
    assert ms[-1].stride_index - ms[0].stride_index >= 3, (ms[0].stride_index, ms[-1].stride_index)
    assert ms[-1].commanded_speed == 0.7
    worst = 0.0
    speeds_seen = {round(m.actual_speed, 9) for m in ms}
    assert len(speeds_seen) >= 4, speeds_seen  # rate-limited: intermediate strides
    for a, b in zip(ms, ms[1:]):
        dt = stamp_s(b) - stamp_s(a)
        assert dt > 0, dt  # (gaps from a loaded machine only widen the bounds below)
        same = b.stride_index == a.stride_index
        assert same or b.stride_index == a.stride_index + 1, (a.stride_index, b.stride_index)
        if same:
            assert b.phase > a.phase
            assert b.actual_speed == a.actual_speed and b.gait_class == a.gait_class
        else:
            assert b.phase < a.phase
            # the new stride's speed moved at most max_accel × T of the last
            assert abs(b.actual_speed - a.actual_speed) <= a_max * a.stride_period + 1e-9
        # position: no jump beyond one sample's travel (|v| dt, with 50 %
        # for the velocity change over the sample, + 0.1 mm)
        for c in "xz":
            dp = getattr(b.com_position, c) - getattr(a.com_position, c)
            vmax = max(abs(getattr(a.com_velocity, c)), abs(getattr(b.com_velocity, c)))
            amax = max(abs(getattr(a.com_acceleration, c)), abs(getattr(b.com_acceleration, c)))
            assert abs(dp) <= 1.5 * (vmax * dt + 0.5 * amax * dt * dt) + 1e-4, (c, dp, vmax, dt, a.stride_index)
            # velocity: no jump beyond what the acceleration integrates over
            # dt (|Δv| ≤ max|a|·dt; the acceleration jumps at touchdown, so
            # the larger end value bounds it), + 1 g·dt: the acceleration
            # is Σ F/m − g (eq. 2.1) from the forces, the velocity the
            # resampled state; within a blended stride (two gaits of other
            # periods mixed in phase) the two disagree by up to ~0.3 g
            # (0.40 g measured). A real jump (a gait switched without the
            # boundary offset: the speeds differ by ≥ 0.1 m/s) is ≳ 5 g·dt
            # at 500 Hz, beyond this.
            dv = getattr(b.com_velocity, c) - getattr(a.com_velocity, c)
            excess = (abs(dv) - 1.5 * amax * dt) / (G * dt)
            worst = max(worst, excess)
            assert excess <= 1.0, (c, dv, amax, dt, a.stride_index, a.phase)
    assert all(abs(m.com_position.y) == 0.0 for m in ms)
    print(f"continuity: {len(ms)} setpoints, speeds {sorted(speeds_seen)}, worst |Δv| excess {worst:.4f} g·dt")


# A library across the walk-run change for the 0.9 m leg: 1.34, 2.0 and
# 2.67 m/s (V = 0.45, 0.675, 0.9; D = 2.5 V^0.6): a walk at the slowest, a
# run at the fastest, every structure tried.
CLASSES = ["intervals:=24", "starts:=2", "library_speeds:=[1.3370, 2.6740, 3]"]
# The trapezoid ½(a₀ + a₁)·dt is the exact integral of an acceleration
# linear over the step; a kink within it (a grid node, the start or end of
# a force jump) leaves at most ½|a₁ − a₀|. Steps over which Σ F/m changes
# by more than this (touchdowns, lift-offs, push-offs at the force bound)
# are not compared, and counted: on the others the trapezoid's error is
# at most 0.025 g, half the check's tolerance.
MAX_STEP_DA = 0.05  # g


@pytest.fixture(scope="module")
def class_library(tmp_path_factory):
    return build_library(tmp_path_factory, "walk-run-0.9m", CLASSES)


def test_walk_to_run_and_back_every_step_follows_from_its_forces(domain, start_node, ros_factory,
                                                                  class_library):
    """cmd_vel across the walk-run change and back, at 1 kHz: every stride
    is a library, solved or transition stride (no blend); between every two
    consecutive samples the velocity changes by (ΣF/m − g)·dt within
    0.05 g·dt (steps over a force jump aside, counted: MAX_STEP_DA) and the
    position by v·dt within 2 mm; the speed steps within the rate limit and
    reaches the commanded one."""
    a_max, lo, hi, rate = 0.5, 1.3370, 2.6740, 1000.0
    node = start_node(domain, ROBOT + [f"library:={class_library}", f"rate_hz:={rate:g}",
                                       f"max_accel_mps2:={a_max}", f"initial_speed_mps:={lo}"])
    ros = ros_factory(domain)
    col = Collector(ros)
    pub = ros.node.create_publisher(Twist, "/gaitopt/cmd_vel", 10)
    node.wait_log("setpoint stream started")
    wait_for(lambda: ros.node.count_subscribers("/gaitopt/cmd_vel") > 0, 10, "cmd_vel matched")
    wait_for(lambda: col.boundaries >= 2, 20, "two strides of the walk")
    command(pub, hi)
    wait_for(lambda: abs(col.msgs[-1].actual_speed - hi) < 1e-6 and col.msgs[-1].source == "library",
             60, f"{hi} m/s reached")
    b0 = col.boundaries
    wait_for(lambda: col.boundaries >= b0 + 1, 10, "a stride at the run")
    command(pub, lo)
    wait_for(lambda: abs(col.msgs[-1].actual_speed - lo) < 1e-6 and col.msgs[-1].source == "library",
             60, f"back at {lo} m/s")
    ms = list(col.msgs)
    sources = {m.source for m in ms}
    assert "transition" in sources and sources <= {"library", "solved", "transition"}, sources
    classes = {m.gait_class for m in ms}
    assert "walk" in classes and len(classes) >= 2, classes
    worst_dv = worst_dx = 0.0
    compared = jumps = lost = 0
    for a, b in zip(ms, ms[1:]):
        dt = stamp_s(b) - stamp_s(a)
        assert dt > 0, dt
        if b.stride_index != a.stride_index:
            assert b.stride_index == a.stride_index + 1
            assert abs(b.actual_speed - a.actual_speed) <= a_max * a.stride_period + 1e-9, \
                (a.actual_speed, b.actual_speed, a.stride_period)
        if dt > 1.5 / rate:
            lost += 1  # a sample lost in between (best effort): no pair
            continue
        for c in "xz":
            dx = getattr(b.com_position, c) - getattr(a.com_position, c)
            v = 0.5 * (getattr(a.com_velocity, c) + getattr(b.com_velocity, c))
            worst_dx = max(worst_dx, abs(dx - v * dt))
        fa = [(l.force.x, l.force.z) for l in a.legs]
        fb = [(l.force.x, l.force.z) for l in b.legs]
        accs = [[sum(f[i] for f in fs) / M - (G if i == 1 else 0.0) for fs in (fa, fb)] for i in (0, 1)]
        if any(abs(acc[1] - acc[0]) > MAX_STEP_DA * G for acc in accs):
            jumps += 1
            continue
        for i, c in enumerate("xz"):
            acc = accs[i]
            dv = getattr(b.com_velocity, c) - getattr(a.com_velocity, c)
            gap = abs(dv / dt - 0.5 * (acc[0] + acc[1])) / G
            worst_dv = max(worst_dv, gap)
        compared += 1
    print(f"walk-run: {len(ms)} setpoints, {compared} steps compared, {jumps} with |Δa| > {MAX_STEP_DA} g (force jumps, steep rises), "
          f"{lost} lost; |Δv/dt − (ΣF/m − g)| ≤ {worst_dv:.3f} g, |Δx − v dt| ≤ {worst_dx * 1e3:.3f} mm; "
          f"sources {sorted(sources)}, classes {sorted(classes)}")
    # most steps that arrived back to back are smooth (a loaded machine
    # loses samples, which leaves no pair to compare)
    assert compared > 0.8 * (len(ms) - 1 - lost), (compared, jumps, lost, len(ms))
    assert worst_dv <= 0.05, worst_dv
    assert worst_dx <= 2e-3, worst_dx


def test_rate_200_hz_over_5_s(domain, start_node, ros_factory, library_cache):
    """rate_hz 200: 1000 ± 5 % setpoints arrive in 5 s, and their stamps
    are 5 ms apart on average (± 5 %)."""
    node = start_node(domain, ROBOT + [f"library:={library_cache}", "rate_hz:=200"])
    ros = ros_factory(domain)
    col = Collector(ros)
    node.wait_log("setpoint stream started")
    wait_for(lambda: len(col.msgs) > 20, 10, "setpoints")
    n0, t0 = len(col.msgs), time.monotonic()
    time.sleep(5.0)
    n1, t1 = len(col.msgs), time.monotonic()
    rate = (n1 - n0) / (t1 - t0)
    window = col.msgs[n0:n1]
    gaps = [round((stamp_s(b) - stamp_s(a)) / 0.005) for a, b in zip(window, window[1:])]
    lost = sum(g - 1 for g in gaps if g > 1)
    arr = col.arrivals[n0:n1]
    stalls = sorted((b - a for a, b in zip(arr, arr[1:])), reverse=True)[:3]
    print(f"rate: {rate:.1f} Hz received, {lost} stamps missing, longest arrival gaps {stalls}")
    assert abs(rate - 200) <= 0.05 * 200, (rate, lost, stalls)
    mean_dt = (stamp_s(window[-1]) - stamp_s(window[0])) / (len(window) - 1)
    assert abs(mean_dt - 0.005) <= 0.05 * 0.005, mean_dt


def test_bad_commands_warn_and_the_stream_goes_on(domain, start_node, ros_factory, library_cache):
    node = start_node(domain, ROBOT + [f"library:={library_cache}", "rate_hz:=100"])
    ros = ros_factory(domain)
    col = Collector(ros)
    pub = ros.node.create_publisher(Twist, "/gaitopt/cmd_vel", 10)
    node.wait_log("setpoint stream started")
    wait_for(lambda: ros.node.count_subscribers("/gaitopt/cmd_vel") > 0, 10, "cmd_vel matched")
    wait_for(lambda: col.msgs, 10, "setpoints")
    lo = col.msgs[-1].actual_speed  # initial speed: the library's slowest
    command(pub, float("nan"))
    node.wait_log("not a finite speed")
    time.sleep(0.2)
    assert col.msgs[-1].commanded_speed == lo  # NaN ignored: command kept
    command(pub, -0.5)
    node.wait_log("clamped to")
    wait_for(lambda: col.msgs[-1].commanded_speed == lo, 5, "negative clamped to the slowest speed")
    command(pub, 50.0)  # far too fast: clamped to the fastest
    wait_for(lambda: col.msgs[-1].commanded_speed > 1.0, 5, "clamped to the fastest speed")
    hi = col.msgs[-1].commanded_speed
    assert math.isclose(hi, 1.1, rel_tol=1e-6), hi
    for _ in range(50):  # a burst: the warning is throttled to one per second
        command(pub, 60.0)
    time.sleep(0.5)
    log = node.log_path.read_text()
    assert log.count("outside the gait library's speed range") <= 3, log[-2000:]
    n = len(col.msgs)
    time.sleep(0.5)
    assert len(col.msgs) > n and node.alive()


def test_library_service_bad_then_good(domain, start_node, ros_factory, library_cache, tmp_path):
    """Unknown path, corrupt cache, empty path: error responses (one generic
    reply for whatever involves the file system: the log names the
    problem); the node keeps serving, and a good load then succeeds."""
    corrupt = tmp_path / "corrupt.json"
    text = library_cache.read_text()
    i = text.index('"library"') + 40
    # a digit after a decimal point: still valid JSON, another number
    j = next(k for k in range(i, len(text)) if text[k].isdigit() and text[k - 1] == ".")
    corrupt.write_text(text[:j] + str((int(text[j]) + 1) % 10) + text[j + 1:])  # one digit flipped
    truncated = tmp_path / "truncated.json"
    truncated.write_text(text[: len(text) // 2])
    node = start_node(domain, ROBOT + [f"library:={tmp_path / 'missing.json'}",
                                       f"library_dir:={library_cache.parent}"])
    node.wait_log("missing.json")
    ros = ros_factory(domain)
    c = load_client(ros)
    # the bad files inside library_dir, beside the good one
    inside = library_cache.parent
    corrupt = shutil.copy(corrupt, inside / f"corrupt-{domain}.json")
    truncated = shutil.copy(truncated, inside / f"truncated-{domain}.json")
    for path, needle in [(inside / "nope", "no such file"), (corrupt, "checksum"),
                         (truncated, "truncated-"), ("", "empty")]:
        r = load(c, path)
        assert not r.success, (path, r.message)
        if path == "":
            assert needle in r.message, (needle, r.message)
        else:
            assert "library_dir" in r.message, r.message
            node.wait_log(needle)
    # the existing service still serves
    oc = ros.node.create_client(OptimizeGait, "/gaitopt/optimize_gait")
    assert oc.wait_for_service(timeout_sec=10)
    q = OptimizeGait.Request()
    q.speed, q.stride_length, q.intervals, q.starts, q.structure = 0.39, 1.36, 30, 1, "s1 d s2 d"
    assert wait(oc.call_async(q), 120).success
    col = Collector(ros)
    r = load(c, library_cache)
    assert r.success, r.message
    assert r.gaits == 4
    assert math.isclose(r.min_speed, 0.4, rel_tol=1e-9) and math.isclose(r.max_speed, 1.1, rel_tol=1e-9)
    node.wait_log("setpoint stream started")
    wait_for(lambda: col.msgs, 10, "setpoints after the good load")


def test_diagnostics_and_corrupt_startup_cache_is_rebuilt(domain, start_node, ros_factory, tmp_path):
    """library_speeds with a corrupt library_cache: the cache is not
    trusted, the library is rebuilt with a warning (progress and the result
    on /diagnostics), and the rewritten cache loads. With setpoint_priority
    the stream's status names its scheduling."""
    cache = tmp_path / "cache.json"
    cache.write_text('{"format": "gaitopt-library-cache", "garbage": tru')
    node = start_node(domain, ROBOT + FAST + [SPEEDS, f"library_cache:={cache}",
                                              f"library_dir:={tmp_path}", "setpoint_priority:=10"])
    ros = ros_factory(domain)
    diags = []
    ros.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    node.wait_log("not used")
    node.wait_log("setpoint stream started", timeout=600)
    wait_for(lambda: any(s.values and dict((kv.key, kv.value) for kv in s.values).get("state") == "ready"
                         for d in diags for s in d.status), 10, "a ready status")
    st = [s for d in diags for s in d.status if s.name == "gaitopt: gait library"]
    ready = [s for s in st if "ready" in s.message]
    assert ready and ready[-1].level in (0, b"\x00") and "4 gaits" in ready[-1].message, [s.message for s in st]
    # progress (published on /diagnostics too, but a build of seconds may
    # end before this subscriber matched; the log has every step)
    for k in range(1, 5):
        assert f"library: {k}/4 speeds solved" in node.log_path.read_text()
    # the stream's own status (1 Hz): its measured rate
    wait_for(lambda: any(s.name == "gaitopt: setpoint stream" and "Hz" in s.message
                         for d in diags for s in d.status), 5, "a setpoint stream status with its rate")
    # setpoint_priority:=10: SCHED_FIFO where permitted, else a warning why
    stream = [s for d in diags for s in d.status if s.name == "gaitopt: setpoint stream" and "Hz" in s.message][-1]
    sched = dict((kv.key, kv.value) for kv in stream.values)["scheduling"]
    if sched != "SCHED_FIFO 10":
        assert sched == "SCHED_OTHER" and "setpoint_priority" in stream.message \
            and "refused" in stream.message and stream.level in (1, b"\x01"), (sched, stream.message)
        assert "setpoint_priority: SCHED_FIFO at priority 10 was refused" in node.log_path.read_text()
    else:
        assert "runs under SCHED_FIFO at priority 10" in node.log_path.read_text()
    assert ready[-1].hardware_id == "/gaitopt"
    c = load_client(ros)
    r = load(c, cache)
    assert r.success and r.gaits == 4, r.message


def test_missing_robot_warns_and_serves(domain, start_node, ros_factory, library_cache):
    node = start_node(domain, [f"library:={library_cache}", "publish_setpoint_shm:=true"])
    node.wait_log("no robot")
    log = node.log_path.read_text()
    assert "leg_length_m" in log and "body_mass_kg" in log, log[-2000:]
    ros = ros_factory(domain)
    c = load_client(ros)
    r = load(c, library_cache)
    assert not r.success and "leg_length_m" in r.message, r.message
    oc = ros.node.create_client(OptimizeGait, "/gaitopt/optimize_gait")
    assert oc.wait_for_service(timeout_sec=10)
    q = OptimizeGait.Request()
    q.speed, q.stride_length, q.intervals, q.starts, q.structure = 0.39, 1.36, 30, 1, "s1 d s2 d"
    assert wait(oc.call_async(q), 120).success
    topics = dict(ros.node.get_topic_names_and_types())
    assert "/gaitopt/setpoint" not in topics, topics


@pytest.mark.parametrize("params,needle", [
    (["leg_length_m:=0.9"], "body_mass_kg"),
    (["body_mass_kg:=30"], "leg_length_m"),
    (ROBOT + ["leg_length_m:=-1"], "leg_length_m"),
    (ROBOT + ["gravity_mps2:=.nan"], "gravity_mps2"),
    (ROBOT + ["library_speeds:=[0.4, 1.1]"], "library_speeds"),
    (ROBOT + ["library_speeds:=[1.1, 0.4, 3]"], "library_speeds"),
    (ROBOT + ["library_speeds:=[0.4, 1.1, 2.5]"], "steps"),
    (ROBOT + ["rate_hz:=5000"], "rate_hz"),
    (ROBOT + ["max_accel_mps2:=0"], "max_accel_mps2"),
    (ROBOT + ["strides:=0"], "strides"),
    (ROBOT + ["time_scale_s:=0.3"], "time_scale_s"),
    (ROBOT + ["library:=/x", "library_speeds:=[0.4, 1.1, 3]"], "library"),
])
def test_bad_parameters_exit_2_naming_the_parameter(params, needle, tmp_path):
    args = [str(NODE_BIN), "--ros-args", "--params-file", str(PARAMS)]
    for p in params:
        args += ["-p", p]
    r = subprocess.run(args, capture_output=True, text=True, timeout=30,
                       env={"ROS_DOMAIN_ID": str(next_domain()), "GAITOPT_LOOPBACK_ONLY": "1",
                            "PATH": "/usr/bin:/bin"})
    assert r.returncode == 2, (params, r.returncode, r.stderr)
    assert needle in r.stderr and "panicked" not in r.stderr, (needle, r.stderr)


def test_shm_setpoints_equal_the_ros_ones(domain, start_node, ros_factory, library_cache):
    """publish_setpoint_shm: every setpoint also goes to iceoryx2; the
    shared-memory copy of a setpoint (matched by stamp) equals the ROS one
    field for field, bit for bit."""
    import shm_setpoint as sps

    service = f"gaitopt_test/setpoint_{uuid.uuid4().hex[:12]}"
    node = start_node(domain, ROBOT + [f"library:={library_cache}", "rate_hz:=200",
                                       "publish_setpoint_shm:=true", f"setpoint_shm_service:={service}"])
    ros = ros_factory(domain)
    col = Collector(ros)
    node.wait_log("setpoint stream started")
    consumer = sps.SetpointConsumer(service)
    got = []
    t0 = time.monotonic()
    while len(got) < 300 and time.monotonic() - t0 < 20:
        m = consumer.receive()
        if m is None:
            time.sleep(0.0005)
        else:
            got.append(m)
    assert len(got) >= 300
    seqs = [m.sequence for m in got]
    assert all(b > a for a, b in zip(seqs, seqs[1:]))
    time.sleep(0.2)
    by_stamp = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m for m in col.msgs}
    matched = 0
    for s in got:
        r = by_stamp.get(s.stamp_ns)
        if r is None:
            continue
        matched += 1
        assert s.stride_index == r.stride_index and s.phase == r.phase
        assert sps.GAIT_CLASSES[s.gait_class] == r.gait_class
        assert s.actual_speed_mps == r.actual_speed and s.commanded_speed_mps == r.commanded_speed
        assert s.stride_period_s == r.stride_period and s.stride_length_m == r.stride_length
        assert list(s.com_position_m) == [r.com_position.x, r.com_position.y, r.com_position.z]
        assert list(s.com_velocity_mps) == [r.com_velocity.x, r.com_velocity.y, r.com_velocity.z]
        for i in range(2):
            a, b = s.legs[i], r.legs[i]
            assert list(a.force_n) == [b.force.x, b.force.y, b.force.z]
            assert a.leg_length_m == b.leg_length and bool(a.contact) == b.contact
            assert a.knee_moment_nm == b.knee_moment
    assert matched >= 100, matched
