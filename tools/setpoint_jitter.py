#!/usr/bin/env python3
"""Benchmark (not a test): inter-arrival jitter of gaitopt_node's setpoint
stream at 500 Hz and 1 kHz, over DDS (~/setpoint, rclpy, loopback) and over
shared memory (iceoryx2, tools/shm_setpoint.py).

    . target/ros_msgs_install/env.sh       # tests/rclpy/setup.sh writes it
    python tools/setpoint_jitter.py --library CACHE.json [--seconds 10] [--json out.json]

For every rate it starts a node (0.9 m, 30 kg robot, the given library, both
outputs on), then listens for `--seconds` over DDS alone and then over
shared memory alone (one transport at a time, so that the two Python
receivers do not compete for the GIL). Reported per transport:

- `arrival`: jitter of the receive times in this process, |Δt_arrival − 1/rate|,
  p50 / p99 / max in µs: what a Python consumer sees, including its own
  wake-up latency (the shared-memory receiver polls every 50 µs);
- `source`: jitter of the node's own send times (header stamps for DDS,
  monotonic_ns for shared memory), the node's timer alone;
- `rate_hz` received and `lost` (sequence gaps, shared memory only).

Without `--library` a small walking library is built first (about a minute).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import uuid
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NODE = Path(os.environ.get("GAITOPT_NODE_BIN", ROOT / "target" / "release" / "gaitopt_node"))
PARAMS = ROOT / "config" / "gaitopt_node.yaml"
ROBOT = ["leg_length_m:=0.9", "body_mass_kg:=30"]
sys.path.insert(0, str(ROOT / "tools"))


def start_node(domain: int, params: list[str], log: Path) -> subprocess.Popen:
    args = [str(NODE), "--ros-args", "--params-file", str(PARAMS)]
    for p in params:
        args += ["-p", p]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), GAITOPT_LOOPBACK_ONLY="1", RUST_LOG="gaitopt=info,warn")
    return subprocess.Popen(args, env=env, stdout=log.open("w"), stderr=subprocess.STDOUT)


def wait_log(log: Path, needle: str, timeout: float) -> None:
    t0 = time.monotonic()
    while needle not in log.read_text(errors="replace"):
        if time.monotonic() - t0 > timeout:
            raise TimeoutError(f"{needle!r} not in {log} within {timeout} s")
        time.sleep(0.05)


def stop(p: subprocess.Popen) -> None:
    if p.poll() is None:
        p.send_signal(signal.SIGTERM)
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()


def pct(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def jitter(times_s: list[float], period_s: float) -> dict:
    d = [abs((b - a) - period_s) * 1e6 for a, b in zip(times_s, times_s[1:])]
    if not d:
        return {}
    return dict(p50_us=round(pct(d, 0.5), 1), p99_us=round(pct(d, 0.99), 1), max_us=round(max(d), 1),
                mean_interval_us=round(1e6 * statistics.fmean(b - a for a, b in zip(times_s, times_s[1:])), 2))


def listen_dds(domain: int, seconds: float, period: float) -> dict:
    import rclpy
    from gaitopt_msgs.msg import GaitSetpoint
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node(f"jitter_{domain}", context=ctx)
    arrivals, stamps = [], []
    qos = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE)

    def cb(m):
        arrivals.append(time.perf_counter())
        stamps.append(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec)

    node.create_subscription(GaitSetpoint, "/gaitopt/setpoint", cb, qos)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    t0 = time.monotonic()
    while not arrivals and time.monotonic() - t0 < 20:
        ex.spin_once(timeout_sec=0.1)
    arrivals.clear()
    stamps.clear()
    t0 = time.monotonic()
    while time.monotonic() - t0 < seconds:
        ex.spin_once(timeout_sec=0.01)
    ex.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=ctx)
    return dict(received=len(arrivals), rate_hz=round(len(arrivals) / seconds, 2),
                arrival=jitter(arrivals, period), source=jitter(stamps, period))


def listen_shm(service: str, seconds: float, period: float) -> dict:
    import shm_setpoint as sps

    c = sps.SetpointConsumer(service)
    arrivals, mono, seqs = [], [], []
    t0 = time.monotonic()
    while time.monotonic() - t0 < seconds:
        m = c.receive()
        if m is None:
            time.sleep(0.00005)
            continue
        arrivals.append(time.perf_counter())
        mono.append(m.monotonic_ns * 1e-9)
        seqs.append(m.sequence)
    lost = sum(b - a - 1 for a, b in zip(seqs, seqs[1:]))
    # drop the history sample handed over at connection
    return dict(received=len(arrivals), rate_hz=round(len(arrivals) / seconds, 2), lost=lost,
                arrival=jitter(arrivals[1:], period), source=jitter(mono[1:], period))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--library", help="library cache file or sweep dir (default: build a small one)")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--rates", default="500,1000")
    ap.add_argument("--domain", type=int, default=190)
    ap.add_argument("--json", help="write the report here too")
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="gaitopt-jitter-"))
    lib = a.library
    if lib is None:
        lib = str(tmp / "library.json")
        log = tmp / "build.log"
        p = start_node(a.domain, ROBOT + ["structure:=s1 d s2 d", "intervals:=24", "starts:=1",
                                          "library_speeds:=[0.4, 1.1, 4]", f"library_cache:={lib}"], log)
        try:
            wait_log(log, "setpoint stream started", 900)
        finally:
            stop(p)
    report = dict(load_average=os.getloadavg(), cpus=os.cpu_count(), seconds=a.seconds, rates={})
    for rate in [float(r) for r in a.rates.split(",")]:
        service = f"gaitopt_jitter/{uuid.uuid4().hex[:10]}"
        log = tmp / f"node-{int(rate)}.log"
        p = start_node(a.domain, ROBOT + [f"library:={lib}", f"rate_hz:={rate}", "publish_setpoint_shm:=true",
                                          f"setpoint_shm_service:={service}"], log)
        try:
            wait_log(log, "setpoint stream started", 60)
            period = 1.0 / rate
            r = dict(dds=listen_dds(a.domain, a.seconds, period), shm=listen_shm(service, a.seconds, period))
        finally:
            stop(p)
        report["rates"][str(int(rate))] = r
        for k in ("dds", "shm"):
            x = r[k]
            print(f"{int(rate):5d} Hz {k}: {x['rate_hz']} Hz received; arrival jitter p50 {x['arrival'].get('p50_us')} µs, "
                  f"p99 {x['arrival'].get('p99_us')} µs; source jitter p50 {x['source'].get('p50_us')} µs, "
                  f"p99 {x['source'].get('p99_us')} µs" + (f"; lost {x['lost']}" if "lost" in x else ""))
    print(f"load average {report['load_average']} on {report['cpus']} CPUs")
    if a.json:
        Path(a.json).write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
