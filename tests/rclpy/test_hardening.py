"""Hardening of gaitopt_node: bounded work per request, prompt
cancel and shutdown replies, a killed client's slot, honest switches, sizes,
start-up validation, reporting. Every test runs its own node on its own
ROS_DOMAIN_ID (see conftest.py), on loopback."""

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from action_msgs.msg import GoalStatus
from gaitopt_msgs.action import OptimizeGait as OptimizeGaitAction
from gaitopt_msgs.srv import OptimizeGait
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters

from conftest import NODE_BIN, PARAMS, ROOT
from test_node import FIG4A, action_client, call, cli_solve, client, request, wait

# The largest request the default limits allow: max_intervals = 1000 for
# single and double stance, auto (3 structures) × 16 starts = 48 = max_jobs.
LARGEST = dict(speed=0.39, stride_length=1.36, intervals=1000, starts=16,
               structure="auto", options="double_intervals = 1000")


def node_answer_time(node, status):
    """The node's own time to answer its last request of `status`, seconds,
    from its debug log line "request N answered `status` after D"."""
    import re

    found = re.findall(r"answered `" + status + r"` after ([0-9.]+)(ms|s|µs)",
                       node.log_path.read_text(errors="replace"))
    assert found, f"no `{status}` answer in the node log"
    value, unit = found[-1]
    return float(value) * {"s": 1.0, "ms": 1e-3, "µs": 1e-6}[unit]


def test_time_limit_bounds_the_largest_request(domain, start_node, ros_factory):
    """Under time_limit_s = 2 the largest allowed request is answered by the
    node within 2 s + 0.5 s (before: 158 s under a 10 s limit), and the slot
    is free again. The client's end-to-end time also holds the transport of
    the 1000-interval gait: a reliable multi-fragment reply sometimes needs
    one more heartbeat round (about 1.1 s, seen with the old and the new
    solver alike), so end to end is bounded at 2 s + 2.5 s."""
    node = start_node(domain, ["time_limit_s:=2.0", "max_concurrent_solves:=1"])
    ros = ros_factory(domain)
    c = client(ros)
    call(c, timeout=10, speed=-1.0, stride_length=1.0)  # the client is known
    t0 = time.monotonic()
    r = call(c, timeout=30, **LARGEST)
    took = time.monotonic() - t0
    print(f"largest request answered in {took:.3f} s: {r.status}: {r.message[:200]}")
    assert r.status == "time_limit", (r.status, r.message)
    assert "time_limit_s" in r.message
    answered = node_answer_time(node, "time_limit")
    assert answered < 2.5, f"the node answered after {answered:.2f} s"
    assert took < 4.5, f"received after {took:.2f} s"
    # the slot frees once the solve has stopped by itself
    t1 = time.monotonic()
    while True:
        r = call(c, timeout=30, **dict(FIG4A, intervals=20))
        if r.status != "busy":
            break
        assert time.monotonic() - t1 < 5.0, "the slot stayed taken"
        time.sleep(0.05)
    assert r.success, r.message


def test_truncated_search_is_reported_as_time_limit(domain, start_node, ros_factory):
    """A search cut short after some starts converged returns the best gait
    so far with status time_limit (success = true), and does not publish it."""
    start_node(domain, ["time_limit_s:=1.0", "max_concurrent_solves:=1", "threads:=1"])
    ros = ros_factory(domain)
    c = client(ros)
    # 16 starts at 200 intervals on one thread take several seconds even with
    # dominated starts pruned, so the 1 s limit always cuts the search short
    r = call(c, timeout=30, speed=0.39, stride_length=1.36, intervals=200, starts=16,
             structure="s1 d s2 d")
    assert r.status == "time_limit", (r.status, r.message)
    if r.success:  # some starts converged within 1 s (the usual case)
        assert "not run" in r.message and "not published" in r.message, r.message
        assert r.trajectory.metabolic_cost > 0 and len(r.trajectory.t) > 10


def test_action_cancel_answers_within_100ms(domain, start_node, ros_factory):
    """Cancelling the largest allowed goal returns its result within 100 ms
    (before: 7.5 s at 96 starts x 2000 intervals)."""
    start_node(domain)
    ros = ros_factory(domain)
    a = action_client(ros)
    took = []
    for _ in range(3):
        feedback = []
        goal = wait(a.send_goal_async(request(OptimizeGaitAction.Goal, **LARGEST),
                                      feedback_callback=lambda f: feedback.append(f.feedback)), 10)
        assert goal.accepted
        result = goal.get_result_async()
        t0 = time.monotonic()
        while not feedback and time.monotonic() - t0 < 10:
            time.sleep(0.001)
        assert feedback and feedback[0].starts_total == 48, feedback
        time.sleep(0.3)  # let the solves get going
        tc = time.monotonic()
        cancel = goal.cancel_goal_async()
        res = wait(result, 5)
        took.append(time.monotonic() - tc)
        assert len(wait(cancel, 5).goals_canceling) == 1
        assert res.status == GoalStatus.STATUS_CANCELED, res.status
        assert res.result.status == "cancelled", res.result.status
        # the next goal may find the slot still held for an iteration or two
        time.sleep(0.5)
    print("cancel to result (s):", [round(t, 4) for t in took])
    assert max(took) < 0.1, took


def test_limits_and_sizes_are_invalid_requests(domain, start_node, ros_factory):
    start_node(domain, ["max_intervals:=400"])
    ros = ros_factory(domain)
    c = client(ros)
    for fields, needles in [
        (dict(FIG4A, intervals=401), ["intervals", "400", "max_intervals"]),
        (dict(FIG4A, starts=17), ["starts", "max_starts"]),
        (dict(FIG4A, structure="auto", starts=16, options="auto_structures = [\"s1 d s2 d\", \"s1 f s2 f\", \"f s1 d s2\", \"s1 d s1 f\"]"),
         ["structures × starts", "64", "max_jobs"]),
        (dict(FIG4A, options="x" * 70_000), ["options", "max_request_bytes"]),
    ]:
        r = call(c, timeout=10, **fields)
        assert r.status == "invalid_request", (fields.get("intervals"), r.status, r.message)
        for n in needles:
            assert n in r.message, (n, r.message)
    # a 4 MiB bad model: answered at once, without echoing it (before: 13-27 s, 4 MiB echo)
    t0 = time.monotonic()
    r = call(c, timeout=30, **dict(FIG4A, model="w" * (4 << 20)))
    took = time.monotonic() - t0
    assert r.status == "invalid_request" and "`model`" in r.message, r.message[:300]
    assert len(r.message) < 2000, len(r.message)
    assert took < 5.0, took
    # a long bad value inside options is cut in the echo
    r = call(c, timeout=10, **dict(FIG4A, options=f'model = "{"w" * 50_000}"'))
    assert r.status == "invalid_request", r.status
    # (the spec's error quotes only the start of the value, the node cuts the rest)
    assert len(r.message.encode()) <= 1100 and "w" * 60 in r.message, len(r.message)
    assert "w" * 2000 not in r.message
    # a duplicated structure list is one structure: 2000 x "s1 d s2 d" x 1 start = 1 job
    many = ", ".join(['"s1 d s2 d"'] * 2000)
    r = call(c, timeout=60, **dict(FIG4A, intervals=20, structure="auto",
                                   options=f"auto_structures = [{many}]"))
    assert r.success, r.message
    r = call(c, **FIG4A)
    assert r.success, r.message


@pytest.mark.parametrize("param", [
    "time_limit_s:=1.9e19", "time_limit_s:=1e300", "time_limit_s:=.inf",
    "reply_match_timeout_s:=1.9e19", "threads:=100000", "max_jobs:=0",
    "intervals:=1500",  # above max_intervals = 1000
])
def test_bad_parameters_fail_at_start_up(param, tmp_path):
    """Values that passed start-up and then panicked (Duration overflow) or
    overloaded the machine on every request are refused at start-up, naming
    the parameter."""
    name = param.split(":=")[0]
    env = dict(os.environ, ROS_DOMAIN_ID="232", GAITOPT_LOOPBACK_ONLY="1")
    r = subprocess.run([str(NODE_BIN), "--ros-args", "--params-file", str(PARAMS), "-p", param],
                       env=env, capture_output=True, text=True, timeout=30)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert f"parameter `{name}`" in r.stderr, r.stderr
    assert "panicked" not in r.stderr


def test_set_parameters_refuses_with_a_reason(domain, start_node, ros_factory):
    """set_parameters used to report success and change nothing."""
    start_node(domain)
    ros = ros_factory(domain)
    sp = ros.node.create_client(SetParameters, "/gaitopt/set_parameters")
    gp = ros.node.create_client(GetParameters, "/gaitopt/get_parameters")
    assert sp.wait_for_service(timeout_sec=20) and gp.wait_for_service(timeout_sec=20)
    value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=5.0)
    res = wait(sp.call_async(SetParameters.Request(
        parameters=[Parameter(name="time_limit_s", value=value)])), 10)
    [r] = res.results
    assert not r.successful
    assert "time_limit_s" in r.reason and "read-only" in r.reason, r.reason
    got = wait(gp.call_async(GetParameters.Request(names=["time_limit_s"])), 10)
    assert got.values[0].double_value == 300.0
    # the same value as now is no change: accepted
    same = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=300.0)
    res = wait(sp.call_async(SetParameters.Request(
        parameters=[Parameter(name="time_limit_s", value=same)])), 10)
    assert res.results[0].successful, res.results[0].reason


def _udp_sockets(pid):
    """Local (address, port) of every UDP socket of process `pid`."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if link.startswith("socket:["):
            inodes.add(link[8:-1])
    out = []
    for table, v6 in (("/proc/net/udp", False), ("/proc/net/udp6", True)):
        try:
            lines = open(table).read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            if f[9] not in inodes:
                continue
            addr, port = f[1].split(":")
            if v6:
                out.append(("v6:" + addr, int(port, 16)))
            else:
                b = bytes.fromhex(addr)[::-1]
                out.append((".".join(map(str, b)), int(port, 16)))
    return out


def test_loopback_only_binds_only_loopback(domain, start_node, ros_factory):
    """GAITOPT_LOOPBACK_ONLY=1 (conftest sets it): every UDP socket binds
    127.0.0.1 (before: all five bound 0.0.0.0), and clients still reach it."""
    node = start_node(domain)
    ros = ros_factory(domain)
    c = client(ros)
    r = call(c, **dict(FIG4A, intervals=20))
    assert r.success, r.message
    socks = _udp_sockets(node.pid())
    print("UDP sockets:", socks)
    assert len(socks) >= 3, socks
    assert all(a.startswith("127.") for a, _ in socks), socks


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_shutdown_signal_cancels_waiting_callers(sig, domain, start_node, ros_factory):
    """On SIGTERM, SIGINT and SIGHUP a service caller and an action goal
    waiting on long solves both get `cancelled` before the node exits
    (before: the service caller never got a reply; SIGHUP killed the node)."""
    node = start_node(domain, ["max_concurrent_solves:=2"])
    ros = ros_factory(domain)
    c = client(ros)
    a = action_client(ros)
    call(c, timeout=10, speed=-1.0, stride_length=1.0)
    fut = c.call_async(request(**LARGEST))
    pos = node.wait_log("solving: 3 structure(s) × 16 start(s)", timeout=20)
    goal = wait(a.send_goal_async(request(OptimizeGaitAction.Goal, **LARGEST)), 10)
    assert goal.accepted
    result = goal.get_result_async()
    node.wait_log("solving: 3 structure(s) × 16 start(s)", timeout=20, start=pos)
    assert not fut.done() and not result.done()
    node.expected_exit = True
    t0 = time.monotonic()
    node.proc.send_signal(sig)
    r = wait(fut, 5)
    took = time.monotonic() - t0
    assert r.status == "cancelled" and not r.success, (r.status, r.message)
    assert "shutting down" in r.message, r.message
    res = wait(result, 5)
    assert res.result.status == "cancelled", (res.status, res.result.status)
    assert res.status == GoalStatus.STATUS_CANCELED, res.status
    assert node.proc.wait(timeout=10) == 0
    print(f"{sig.name}: service reply after {took:.3f} s")
    assert took < 2.0, took
    log = node.log_path.read_text()
    assert "\x1b[" not in log, "ANSI colour codes in a log that is not a terminal"
    assert "panicked" not in log


CLIENT = textwrap.dedent("""
    import sys, time, rclpy
    from gaitopt_msgs.srv import OptimizeGait
    rclpy.init(domain_id=int(sys.argv[1]))
    node = rclpy.create_node("doomed_client")
    c = node.create_client(OptimizeGait, "/gaitopt/optimize_gait")
    assert c.wait_for_service(timeout_sec=20)
    c.call_async(OptimizeGait.Request(speed=0.39, stride_length=1.36, intervals=1000,
                                      starts=16, structure="auto"))
    print("sent", flush=True)
    while True:
        rclpy.spin_once(node, timeout_sec=0.1)
""")

SHORT_LEASE = """<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="short_lease" is_default_profile="true">
    <rtps><builtin><discovery_config>
      <leaseDuration><sec>2</sec></leaseDuration>
      <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
    </discovery_config></builtin></rtps>
  </participant>
</profiles>
"""


ACTION_CLIENT = textwrap.dedent("""
    import sys, rclpy
    from rclpy.action import ActionClient
    from gaitopt_msgs.action import OptimizeGait
    rclpy.init(domain_id=int(sys.argv[1]))
    node = rclpy.create_node("doomed_action_client")
    a = ActionClient(node, OptimizeGait, "/gaitopt/optimize_gait_action")
    assert a.wait_for_server(timeout_sec=20)
    sent = a.send_goal_async(OptimizeGait.Goal(speed=0.39, stride_length=1.36,
                                               intervals=1000, starts=16, structure="auto"))
    rclpy.spin_until_future_complete(node, sent, timeout_sec=20)
    assert sent.result().accepted
    sent.result().get_result_async()
    print("accepted", flush=True)
    while True:
        rclpy.spin_once(node, timeout_sec=0.1)
""")

IDLE_ACTION_CLIENT = textwrap.dedent("""
    import sys, rclpy
    from rclpy.action import ActionClient
    from gaitopt_msgs.action import OptimizeGait
    rclpy.init(domain_id=int(sys.argv[1]))
    node = rclpy.create_node("idle_action_client")
    a = ActionClient(node, OptimizeGait, "/gaitopt/optimize_gait_action")
    assert a.wait_for_server(timeout_sec=20)
    sent = a.send_goal_async(OptimizeGait.Goal(speed=0.39, stride_length=1.36, intervals=20,
                                               starts=1, structure="s1 d s2 d"))
    rclpy.spin_until_future_complete(node, sent, timeout_sec=20)
    assert sent.result().accepted
    print("accepted", flush=True)  # and never asks for the result
    while True:
        rclpy.spin_once(node, timeout_sec=0.1)
""")

ACTIVE = (GoalStatus.STATUS_ACCEPTED, GoalStatus.STATUS_EXECUTING, GoalStatus.STATUS_CANCELING)


def goal_statuses(ros):
    """The action's latched status topic: a list that receives every
    GoalStatusArray."""
    from action_msgs.msg import GoalStatusArray
    from test_node import LATCHED

    got = []
    ros.node.create_subscription(GoalStatusArray, "/gaitopt/optimize_gait_action/_action/status",
                                 got.append, LATCHED)
    return got


class Doomed:
    """A client process (`script`, on `domain`) under the 2 s lease of
    SHORT_LEASE, which prints `ready` once its request is in; killed on exit."""

    def __init__(self, tmp_path, script, domain, ready):
        profile = tmp_path / "short_lease.xml"
        profile.write_text(SHORT_LEASE)
        env = dict(os.environ, FASTDDS_DEFAULT_PROFILES_FILE=str(profile))
        self.proc = subprocess.Popen([sys.executable, "-c", script, str(domain)], env=env,
                                     stdout=subprocess.PIPE, text=True)
        self.ready = ready

    def __enter__(self):
        assert self.proc.stdout.readline().strip() == self.ready
        return self

    def kill(self):
        self.proc.kill()
        self.proc.wait()
        return time.monotonic()

    def __exit__(self, *exc):
        if self.proc.poll() is None:
            self.proc.kill()


def killed_client_frees_its_slot(domain, start_node, ros_factory, tmp_path, script, ready):
    """The shared body of the killed-client tests: a doomed client's largest
    request takes the one slot; after the kill the slot is free within 15 s
    (the lease is 2 s) and the node logs why. Returns the test's Ros."""
    node = start_node(domain, ["max_concurrent_solves:=1", "time_limit_s:=120.0"])
    with Doomed(tmp_path, script, domain, ready) as doomed:
        node.wait_log("solving: 3 structure(s) × 16 start(s)", timeout=20)
        ros = ros_factory(domain)
        statuses = goal_statuses(ros)
        c = client(ros)
        r = call(c, timeout=10, **dict(FIG4A, intervals=20))
        assert r.status == "busy", (r.status, r.message)
        t0 = doomed.kill()
        while True:
            r = call(c, timeout=30, **dict(FIG4A, intervals=20))
            if r.status != "busy":
                break
            assert time.monotonic() - t0 < 15.0, "the killed client's slot was not freed"
            time.sleep(0.2)
        print(f"slot free {time.monotonic() - t0:.2f} s after the kill")
        assert r.success, r.message
        node.wait_log("is gone; cancelling its solve", timeout=1)
    return statuses


def wait_ended(statuses):
    """The last status list once no goal in it is active (within 5 s)."""
    t0 = time.monotonic()
    while not (statuses and statuses[-1].status_list
               and all(s.status not in ACTIVE for s in statuses[-1].status_list)):
        assert time.monotonic() - t0 < 5.0, f"a goal stayed active: {statuses[-1:]}"
        time.sleep(0.05)
    return [s.status for s in statuses[-1].status_list]


def test_killed_client_frees_its_slot(domain, start_node, ros_factory, tmp_path):
    """A SIGKILLed client's solve is cancelled once its reply reader is gone
    (its participant's lease, 2 s here, ran out), so the slot is free long
    before the solve would have ended (before: held until the time limit)."""
    killed_client_frees_its_slot(domain, start_node, ros_factory, tmp_path, CLIENT, "sent")


def test_killed_action_client_frees_its_slot(domain, start_node, ros_factory, tmp_path):
    """A SIGKILLed action client's goal is cancelled once its goal reply
    reader is gone (its lease, 2 s here, ran out): the slot is free long
    before the solve would have ended, and the goal ends aborted on the
    status topic (before: the slot was held until the solve ended, minutes
    for this goal, and the goal stayed executing in every status message)."""
    statuses = killed_client_frees_its_slot(domain, start_node, ros_factory, tmp_path,
                                            ACTION_CLIENT, "accepted")
    assert wait_ended(statuses) == [GoalStatus.STATUS_ABORTED]


def test_killed_client_ends_the_wait_for_its_result(domain, start_node, ros_factory, tmp_path):
    """A client killed after its solve ended, before it asked for the result,
    ends the result's wait once its lease (2 s) ran out, not after the 10 s
    wait, and the goal ends with its real status (succeeded)."""
    node = start_node(domain)
    ros = ros_factory(domain)
    statuses = goal_statuses(ros)
    with Doomed(tmp_path, IDLE_ACTION_CLIENT, domain, "accepted") as doomed:
        node.wait_log("solved", timeout=20)
        t0 = doomed.kill()
        node.wait_log("ends unclaimed (Succeeded): its client is gone", timeout=9)
        print(f"the wait ended {time.monotonic() - t0:.2f} s after the kill")
    assert wait_ended(statuses) == [GoalStatus.STATUS_SUCCEEDED]


def test_unclaimed_goal_leaves_the_status_list(domain, start_node, ros_factory):
    """A goal whose client never asks for its result ends, 10 s after its
    solve, with its real end status (succeeded), instead of staying executing
    in every status message for the node's lifetime."""
    node = start_node(domain)
    ros = ros_factory(domain)
    statuses = goal_statuses(ros)
    a = action_client(ros)
    goal = wait(a.send_goal_async(request(OptimizeGaitAction.Goal, **dict(FIG4A, intervals=20))), 10)
    assert goal.accepted
    node.wait_log("no client asked for its result within 10 s", timeout=20)
    assert wait_ended(statuses) == [GoalStatus.STATUS_SUCCEEDED]


def test_metabolic_cost_and_objective(domain, start_node, ros_factory, tmp_path):
    """metabolic_cost is the exact b1 W+ + b2 W- (default b1 = b2 = 1); the
    node's default formulation is exact, so the minimised cost is the
    metabolic cost and the objective adds only the regularization; the cost
    of transport is metabolic_cost / D; all equal to the CLI's JSON."""
    start_node(domain)
    ros = ros_factory(domain)
    r = call(client(ros), **FIG4A)
    assert r.success, r.message
    t = r.trajectory
    assert math.isclose(t.metabolic_cost, t.positive_work + t.negative_work, rel_tol=1e-9)
    assert t.cost_formulation == "exact" and t.cost_smoothing == 0.0
    assert t.cost == t.metabolic_cost
    # objective = cost + ρ Σ (Δ²u)², ρ = 1e-6: here about 0.1 % of the cost
    assert t.cost < t.objective < 1.01 * t.cost
    assert math.isclose(t.cost_of_transport, t.metabolic_cost / t.stride_length, rel_tol=1e-12)
    ref = cli_solve(tmp_path, FIG4A)
    assert math.isclose(t.metabolic_cost, ref["metabolic_cost"], rel_tol=1e-9)
    assert math.isclose(t.objective, ref["objective"], rel_tol=1e-9)
    assert ref["cost_formulation"] == "exact"
    assert "metabolic cost" in r.message
    # with the paper's smoothing the formulation says so, and the smoothed
    # cost lies above the exact one
    r = call(client(ros), **FIG4A, options="smoothing = 0.01")
    assert r.success, r.message
    t = r.trajectory
    assert t.cost_formulation == "smoothed" and t.cost_smoothing == 0.01
    assert t.cost > t.metabolic_cost


def test_soak_memory_is_flat_without_subscribers(domain, start_node, ros_factory):
    """The short CI version of tools/soak_node.py: 40 solves at 400 intervals
    with nobody subscribed to the latched topics, every one a success, RSS
    within a loose bound. A 400-interval solve's own allocations make the
    RSS swing by several MB, so this is a smoke test of the script and of a
    gross leak; the exact regression test of the rustdds fix (+99 kB per
    solve before) is tests/ros_latched_memory.rs, and the long run
    (tools/soak_node.py --requests 1000) is in the README."""
    node = start_node(domain, ["threads:=1"])
    r = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "soak_node.py"), "--domain", str(domain),
         "--pid", str(node.pid()), "--requests", "40", "--warmup", "10", "--intervals", "400",
         "--json"],
        capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    rep = json.loads(r.stdout.strip().splitlines()[-1])
    print("soak:", rep)
    assert rep["failures"] == 0, rep
    # smoke bounds against a gross leak (≥ 300 kB per solve, 12 MB over the
    # 40): the old leak (99 kB per solve, ~2.5 MB over these requests) is too
    # close to the noise to tell here, and its exact regression test is
    # tests/ros_latched_memory.rs. The floor usually grows ~1.1 MB, but once
    # in about five full-suite runs it stepped once by 8.8 MB (allocator
    # retention after one solve; flat afterwards), so the old 3 MB bound
    # failed on noise; 12 MB still catches a gross leak.
    assert rep["rss_floor_growth_kb"] < 12000, rep
    assert rep["rss_growth_kb"] < 12000, rep
