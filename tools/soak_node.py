#!/usr/bin/env python3
"""Soak test of gaitopt_node: many solves in a row, nobody subscribed to the
latched topics, the node's RSS sampled as it goes.

    . target/ros_msgs_install/env.sh        # rclpy + gaitopt_msgs (tests/rclpy/setup.sh)
    tools/soak_node.py --intervals 20                # 10,000 calls, starts its own node
    tools/soak_node.py --intervals 20 --action       # 10,000 action goals
    tools/soak_node.py --pid PID --domain D --requests 1000      # an already running node

Every request is fig. 4a (V = 0.39, D = 1.36, walking, 1 start) at
`--intervals`, a service call, or with `--action` an action goal whose
feedback is received and whose result is asked for. After `--warmup` requests (allocator and caches settle) the
RSS is the baseline; the report gives the growth from there to the end, the
growth per request, the growth of the RSS floor (minimum over the first and
the last tenth of the requests, which a solve's transient allocations do not
lift), and the failures (any reply that is not a success). It
stops by itself after `--requests` or `--max-seconds`. With `--json` the
last line of stdout is a JSON summary.
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError(f"no VmRSS for pid {pid}")


def action_goal(executor, action, goal, timeout):
    """One goal to its result (None if not accepted or no result in time)."""
    feedback = []
    sent = action.send_goal_async(goal, feedback_callback=feedback.append)
    executor.spin_until_future_complete(sent, timeout_sec=timeout)
    handle = sent.result()
    if handle is None or not handle.accepted:
        return None
    res = handle.get_result_async()
    executor.spin_until_future_complete(res, timeout_sec=timeout)
    return None if res.result() is None else res.result().result


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--requests", type=int, default=10000)
    # long enough that the allocator's and the caches' start-up growth is
    # over: a baseline taken earlier mistakes it for a leak
    ap.add_argument("--warmup", type=int, default=2000)
    ap.add_argument("--intervals", type=int, default=400)
    ap.add_argument("--domain", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "77")))
    ap.add_argument("--pid", type=int, help="RSS of this running node (default: start one)")
    ap.add_argument("--node-bin", default=str(ROOT / "target" / "release" / "gaitopt_node"))
    ap.add_argument("--report-every", type=int, default=100)
    ap.add_argument("--max-seconds", type=float, default=7 * 24 * 3600)
    ap.add_argument("--timeout", type=float, default=120.0, help="per request, s")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--action", action="store_true", help="goals of the action, not service calls")
    a = ap.parse_args()
    if a.requests < 1 or a.warmup < 0 or a.warmup >= a.requests:
        ap.error("need 0 <= --warmup < --requests")

    import rclpy
    from gaitopt_msgs.srv import OptimizeGait

    node_proc = None
    pid = a.pid
    if pid is None:
        env = dict(os.environ, ROS_DOMAIN_ID=str(a.domain), GAITOPT_LOOPBACK_ONLY="1",
                   ROS_DISTRO="kilted")
        node_proc = subprocess.Popen(
            [a.node_bin, "--ros-args", "--params-file", str(ROOT / "config" / "gaitopt_node.yaml"),
             "-p", "threads:=1"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        pid = node_proc.pid
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=a.domain)
    node = rclpy.create_node("gaitopt_soak", context=ctx)
    client = node.create_client(OptimizeGait, "/gaitopt/optimize_gait")
    if a.action:
        from rclpy.action import ActionClient
        from gaitopt_msgs.action import OptimizeGait as OptimizeGaitAction
        action = ActionClient(node, OptimizeGaitAction, "/gaitopt/optimize_gait_action")
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    out = sys.stderr if a.json else sys.stdout
    t_start = time.monotonic()
    failures = 0
    samples = []
    every = []  # RSS after every request past the warm-up
    base = None
    done = 0
    try:
        if not client.wait_for_service(timeout_sec=30):
            raise SystemExit("soak_node: service not available within 30 s")
        if a.action and not action.wait_for_server(timeout_sec=30):
            raise SystemExit("soak_node: action server not available within 30 s")
        fields = dict(speed=0.39, stride_length=1.36, structure="s1 d s2 d",
                      intervals=a.intervals, starts=1)
        req = OptimizeGait.Request(**fields)
        for i in range(1, a.requests + 1):
            if a.action:
                r = action_goal(executor, action, OptimizeGaitAction.Goal(**fields), a.timeout)
            else:
                fut = client.call_async(req)
                executor.spin_until_future_complete(fut, timeout_sec=a.timeout)
                r = fut.result()
            if r is None or not r.success:
                failures += 1
                print(f"request {i}: {'no reply' if r is None else r.status + ': ' + r.message}", file=out)
            done = i
            if i > a.warmup:
                every.append(rss_kb(pid))
            if i == a.warmup:
                base = rss_kb(pid)
            if i % a.report_every == 0 or i == a.requests:
                rss = rss_kb(pid)
                samples.append((i, rss))
                print(f"{i} requests, {time.monotonic() - t_start:.0f} s: RSS {rss / 1024:.1f} MiB"
                      + (f" ({(rss - base) / 1024:+.2f} MiB since request {a.warmup})" if base else ""),
                      file=out, flush=True)
            if time.monotonic() - t_start > a.max_seconds:
                break
    finally:
        end = rss_kb(pid)
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        if node_proc is not None:
            node_proc.send_signal(signal.SIGTERM)
            try:
                node_proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                node_proc.kill()
    base = base if base is not None else end
    counted = max(done - a.warmup, 1)
    # A solve's transient allocations make the RSS swing upwards; the floor
    # (the minimum over a window) is what a leak moves.
    w = max(5, len(every) // 10)
    floor_growth = (min(every[-w:]) - min(every[:w])) if len(every) >= 2 * w else 0
    summary = dict(requests=done, rss_floor_growth_kb=floor_growth, warmup=a.warmup, intervals=a.intervals, failures=failures,
                   rss_base_kb=base, rss_end_kb=end, rss_growth_kb=end - base,
                   rss_growth_per_request_kb=(end - base) / counted,
                   seconds=round(time.monotonic() - t_start, 1), samples=samples)
    if a.json:
        print(json.dumps(summary))
    else:
        print(f"RSS growth after the warm-up: {(end - base) / 1024:+.2f} MiB over {counted} requests "
              f"({(end - base) / counted:+.2f} kB per request); floor (min over {w} requests) "
              f"{floor_growth / 1024:+.2f} MiB; {failures} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
