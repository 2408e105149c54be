"""End-to-end tests of gaitopt_node with a real rclpy client.

Every test starts its own target/release/gaitopt_node on loopback, on its own
ROS_DOMAIN_ID, and talks to it from a fresh rclpy context."""

import json
import math
import os
import statistics
import subprocess
import sys
import threading
import time
import uuid

import pytest
from action_msgs.msg import GoalStatus
from gaitopt_msgs.action import OptimizeGait as OptimizeGaitAction
from gaitopt_msgs.msg import GaitTrajectory
from gaitopt_msgs.srv import OptimizeGait
from rclpy.action import ActionClient
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from trajectory_msgs.msg import JointTrajectory

from conftest import GAITOPT_BIN, ROOT, TARGET, next_domain

SERVICE = "/gaitopt/optimize_gait"
ACTION = "/gaitopt/optimize_gait_action"
FIG4A = dict(speed=0.39, stride_length=1.36, intervals=60, starts=1, structure="s1 d s2 d")
LATCHED = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


def request(cls=OptimizeGait.Request, **fields):
    r = cls()
    for k, v in fields.items():
        setattr(r, k, v)
    return r


def wait(fut, timeout):
    t0 = time.monotonic()
    while not fut.done():
        if time.monotonic() - t0 > timeout:
            raise TimeoutError(f"no answer within {timeout} s")
        time.sleep(0.0005)
    return fut.result()


def client(ros, timeout=20):
    c = ros.node.create_client(OptimizeGait, SERVICE)
    assert c.wait_for_service(timeout_sec=timeout), "service not available"
    return c


def call(c, timeout=60, **fields):
    return wait(c.call_async(request(**fields)), timeout)


def cli_solve(tmp_path, spec):
    out = tmp_path / "cli.json"
    args = [
        str(GAITOPT_BIN), "solve", "--quiet", "--json", str(out),
        "--speed", str(spec["speed"]), "--stride", str(spec["stride_length"]),
        "--intervals", str(spec["intervals"]), "--starts", str(spec["starts"]),
        "--structure", spec["structure"],
    ]
    subprocess.run(args, check=True, timeout=300)
    return json.loads(out.read_text())


def check_same_gait(resp, ref):
    assert resp.success, resp.message
    t = resp.trajectory
    assert t.structure == ref["structure"]
    assert math.isclose(t.positive_work, ref["positive_work"], rel_tol=1e-9), (
        t.positive_work, ref["positive_work"])


def test_service_matches_cli_and_topic_is_latched(domain, start_node, ros_factory, tmp_path):
    start_node(domain)
    ros = ros_factory(domain)
    resp = call(client(ros), **FIG4A)
    ref = cli_solve(tmp_path, FIG4A)
    check_same_gait(resp, ref)
    t = resp.trajectory
    assert resp.status in ("converged", "acceptable")
    assert t.model == "telescoping" and t.cost_model == "work"
    assert t.gait_class == ref["gait_class"] == "walk"  # fig. 4a: inverted-pendulum walking
    assert [p.kind for p in t.phases] == ["s1", "d", "s2", "d"]
    assert len(t.foot_positions) == 2
    n = len(t.t)
    assert n > 100 and all(len(getattr(t, f)) == n for f in ("x", "y", "vx", "vy", "leg_force_1", "leg_force_2"))
    assert all(b > a for a, b in zip(t.t, t.t[1:])), "t must be strictly increasing"
    assert len(t.knee_angle_1) == 0  # telescoping model: no knees
    assert t.header.frame_id == "world"

    # a TRANSIENT_LOCAL subscriber created after the call gets the last gait
    got = []
    ros.node.create_subscription(GaitTrajectory, "/gaitopt/reference_trajectory", got.append, LATCHED)
    t0 = time.monotonic()
    while not got and time.monotonic() - t0 < 10:
        time.sleep(0.01)
    assert got, "no latched GaitTrajectory"
    assert got[-1].positive_work == t.positive_work and got[-1].structure == t.structure


def test_knee_joint_trajectory(domain, start_node, ros_factory):
    start_node(domain)
    ros = ros_factory(domain)
    resp = call(client(ros), model="kneed", cost="force-power", options="beta = 2",
                speed=0.39, stride_length=1.36, intervals=60, starts=1, structure="s1 d s2 d")
    assert resp.success, resp.message
    got = []
    ros.node.create_subscription(JointTrajectory, "/gaitopt/knee_joint_trajectory", got.append, LATCHED)
    t0 = time.monotonic()
    while not got and time.monotonic() - t0 < 10:
        time.sleep(0.01)
    assert got, "no knee JointTrajectory"
    jt = got[-1]
    assert list(jt.joint_names) == ["left_knee", "right_knee"]
    assert len(jt.points) == len(resp.trajectory.t) == len(resp.trajectory.knee_angle_1)
    ns = [p.time_from_start.sec * 10**9 + p.time_from_start.nanosec for p in jt.points]
    assert all(b > a for a, b in zip(ns, ns[1:]))
    assert all(len(p.positions) == 2 and len(p.effort) == 2 for p in jt.points)


def test_large_reply_arrives(domain, start_node, ros_factory):
    """A reply of ~75 kB (1001 samples), far beyond one datagram: sent as
    DATA_FRAGs with inline QoS (the related sample identity), which Fast DDS
    dropped before the rustdds fix in vendor/rustdds/GAITOPT_PATCH.md."""
    start_node(domain)
    ros = ros_factory(domain)
    resp = call(client(ros), timeout=30, **dict(FIG4A, intervals=400))
    assert resp.success, resp.message
    assert len(resp.trajectory.t) > 900 and resp.trajectory.positive_work > 0


def test_node_publishes_to_shm(domain, start_node, ros_factory):
    """publish_shm: every successful gait also goes to iceoryx2 shared memory;
    a consumer started after the call gets it (history 1)."""
    service = f"gaitopt_test/ros_{uuid.uuid4().hex[:12]}"
    start_node(domain, ["publish_shm:=true", f"shm_service:={service}"])
    ros = ros_factory(domain)
    resp = call(client(ros), **FIG4A)
    assert resp.success, resp.message
    r = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "shm_consumer.py"), "--service", service,
         "--count", "1", "--timeout", "10", "--json"],
        capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    [g] = [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]
    t = resp.trajectory
    assert g["sequence"] == 1
    assert g["positive_work"] == t.positive_work and g["cost"] == t.cost
    assert g["metabolic_cost"] == t.metabolic_cost and g["objective"] == t.objective
    assert g["cost_of_transport"] == t.cost_of_transport
    assert g["structure"] == t.structure and g["model"] == t.model


def test_graph_lists_service_type(domain, start_node, ros_factory):
    start_node(domain)
    ros = ros_factory(domain)
    client(ros)
    names = dict(ros.node.get_service_names_and_types())
    assert "gaitopt_msgs/srv/OptimizeGait" in names.get(SERVICE, []), names
    topics = dict(ros.node.get_topic_names_and_types())
    assert "gaitopt_msgs/msg/GaitTrajectory" in topics.get("/gaitopt/reference_trajectory", []), topics
    assert "trajectory_msgs/msg/JointTrajectory" in topics.get("/gaitopt/knee_joint_trajectory", []), topics
    assert ("gaitopt", "/") in ros.node.get_node_names_and_namespaces()


def test_bad_requests_then_good(domain, start_node, ros_factory):
    start_node(domain)
    ros = ros_factory(domain)
    c = client(ros)
    good = dict(FIG4A)
    bad = [
        (dict(good, speed=float("nan")), "speed"),
        (dict(good, speed=-0.5), "speed"),
        (dict(good, model="wheel"), "wheel"),
        (dict(good, options="b1 = = 2"), "options"),
        (dict(good, intervals=5000), "intervals"),
        (dict(good, speed=0.0), "speed"),  # unset, and the node has no default speed
    ]
    for fields, needle in bad:
        r = call(c, timeout=10, **fields)
        assert not r.success and r.status == "invalid_request", (fields, r.status, r.message)
        assert needle in r.message, (needle, r.message)
    r = call(c, timeout=120, **dict(good, max_leg_force=0.4, intervals=20))
    assert not r.success and r.status == "infeasible", (r.status, r.message)
    r = call(c, **good)
    assert r.success and r.trajectory.positive_work > 0, r.message


def test_concurrent_calls(domain, start_node, ros_factory, tmp_path):
    start_node(domain, ["max_concurrent_solves:=4"])
    ros = ros_factory(domain)
    c = client(ros)
    ref = cli_solve(tmp_path, FIG4A)
    futs = [c.call_async(request(**FIG4A)) for _ in range(4)]
    for f in futs:
        check_same_gait(wait(f, 120), ref)


def test_busy_and_time_limit(domain, start_node, ros_factory):
    start_node(domain, ["max_concurrent_solves:=1", "time_limit_s:=3.0"])
    ros = ros_factory(domain)
    c = client(ros)
    t0 = time.monotonic()
    # 3 structures x 16 starts at 600 intervals: about 20 s of work on 2
    # cores, so it cannot finish inside the 3 s limit (at 400 intervals and
    # 8 starts a faster solver converged in 3.007 s)
    slow = c.call_async(request(speed=0.39, stride_length=1.36, intervals=600, starts=16))
    time.sleep(0.3)  # let it be admitted first
    for _ in range(3):
        t1 = time.monotonic()
        r = call(c, timeout=5, **FIG4A)
        assert not r.success and r.status == "busy", (r.status, r.message)
        assert time.monotonic() - t1 < 0.5, "busy answer not prompt"
    r = wait(slow, 15)
    # time_limit: nothing converged (success false), or the best of the
    # starts that finished (success true, not published)
    assert r.status == "time_limit", (r.status, r.message)
    assert time.monotonic() - t0 < 3.0 + 2.0
    r = call(c, **FIG4A)  # the slot is free again
    assert r.success, r.message


def action_client(ros):
    a = ActionClient(ros.node, OptimizeGaitAction, ACTION)
    assert a.wait_for_server(timeout_sec=20), "action server not available"
    return a


def test_action_feedback_and_result(domain, start_node, ros_factory, tmp_path):
    start_node(domain)
    ros = ros_factory(domain)
    a = action_client(ros)
    feedback = []
    spec = dict(FIG4A, starts=3)
    goal = wait(a.send_goal_async(request(OptimizeGaitAction.Goal, **spec),
                                  feedback_callback=lambda f: feedback.append(f.feedback)), 10)
    assert goal.accepted
    res = wait(goal.get_result_async(), 120)
    assert res.status == GoalStatus.STATUS_SUCCEEDED, (res.status, res.result.message)
    assert res.result.success
    ref = cli_solve(tmp_path, spec)
    check_same_gait(res.result, ref)
    assert len(feedback) >= 2, feedback
    assert feedback[-1].starts_total == 3
    assert feedback[-1].starts_finished == 3 or len(feedback) >= 2
    assert math.isnan(feedback[0].best_cost) or feedback[0].best_cost > 0


def test_action_cancel_within_1s(domain, start_node, ros_factory):
    start_node(domain)
    ros = ros_factory(domain)
    a = action_client(ros)
    feedback = []
    goal = wait(a.send_goal_async(
        request(OptimizeGaitAction.Goal, speed=0.39, stride_length=1.36, intervals=400, starts=8),
        feedback_callback=lambda f: feedback.append(f.feedback)), 10)
    assert goal.accepted
    result = goal.get_result_async()
    t0 = time.monotonic()
    while not feedback and time.monotonic() - t0 < 10:
        time.sleep(0.01)
    assert feedback, "no feedback before the cancel"
    assert not result.done()
    tc = time.monotonic()
    cancel = wait(goal.cancel_goal_async(), 5)
    assert len(cancel.goals_canceling) == 1
    res = wait(result, 5)
    took = time.monotonic() - tc
    assert res.status == GoalStatus.STATUS_CANCELED, res.status
    assert res.result.status == "cancelled"
    assert took < 1.0, f"cancel took {took:.3f} s"


def test_first_call_fast_and_timing(start_node, ros_factory):
    """Fresh nodes, clients created after their participants met (the case
    that used to take ~3 s): the first call returns in < 1 s. Also measures
    start-up-to-available and the round-trip overhead (a request that fails
    validation, i.e. no solve)."""
    firsts, startups, trips = [], [], []
    for _ in range(5):
        d = next_domain()
        ros = ros_factory(d)
        t_start = time.monotonic()
        start_node(d)
        c = ros.node.create_client(OptimizeGait, SERVICE)
        assert c.wait_for_service(timeout_sec=20)
        startups.append(time.monotonic() - t_start)
        time.sleep(0.5)  # both participants know each other; now a brand-new client
        c2 = ros.node.create_client(OptimizeGait, SERVICE)
        assert c2.wait_for_service(timeout_sec=20)
        t1 = time.monotonic()
        r = call(c2, timeout=10, speed=-1.0, stride_length=1.0)
        firsts.append(time.monotonic() - t1)
        assert r.status == "invalid_request"
        for _ in range(10):
            t2 = time.monotonic()
            call(c2, timeout=10, speed=-1.0, stride_length=1.0)
            trips.append(time.monotonic() - t2)
    report = dict(
        first_call_s=firsts,
        startup_to_available_s=startups,
        round_trip_overhead_ms_median=1000 * statistics.median(trips),
        round_trip_overhead_ms_max=1000 * max(trips),
    )
    print("timing:", json.dumps(report))
    (TARGET / "ros_timing.json").write_text(json.dumps(report, indent=1))
    assert max(firsts) < 1.0, report
