"""Fixtures of the rclpy end-to-end tests: a real gaitopt_node on loopback,
each test on its own ROS_DOMAIN_ID, and a fresh rclpy context per test."""

import fcntl
import itertools
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
NODE_BIN = Path(os.environ.get("GAITOPT_NODE_BIN", TARGET / "release" / "gaitopt_node"))
GAITOPT_BIN = Path(os.environ.get("GAITOPT_BIN", TARGET / "release" / "gaitopt"))
PARAMS = ROOT / "config" / "gaitopt_node.yaml"

# Domain ids 0..232 are valid for Fast DDS; start away from 0 (real robots).
# Every domain is claimed with an exclusive lock file that this process holds
# until it exits, so that two copies of the suite running at the same time
# (or other programs using these locks) never share a domain.
_domains = itertools.count(int(os.environ.get("GAITOPT_TEST_DOMAIN_BASE", "60")))
_LOCK_DIR = Path(os.environ.get("GAITOPT_TEST_LOCK_DIR", "/tmp/gaitopt-ros-domains"))
_held_locks = []


def next_domain():
    _LOCK_DIR.mkdir(parents=True, exist_ok=True)
    for d in _domains:
        assert d <= 232, "ran out of ROS domain ids"
        f = open(_LOCK_DIR / f"domain-{d}.lock", "w")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _held_locks.append(f)
        return d
    raise AssertionError("ran out of ROS domain ids")


class NodeProcess:
    """A running gaitopt_node."""

    def __init__(self, domain, params=(), log=None, env=None):
        assert NODE_BIN.exists(), f"{NODE_BIN} missing: cargo build --release first"
        self.domain = domain
        extra_env = env
        env = dict(os.environ)
        env.update(
            ROS_DOMAIN_ID=str(domain),
            GAITOPT_LOOPBACK_ONLY="1",
            ROS_DISTRO="kilted",
        )
        env.setdefault("RUST_LOG", "gaitopt=debug,rustdds=error,warn")
        env.update(extra_env or {})
        args = [str(NODE_BIN), "--ros-args", "--params-file", str(PARAMS)]
        for p in params:
            args += ["-p", p]
        self.log_path = log
        self.log = open(log, "w") if log else subprocess.DEVNULL
        self.started = time.monotonic()
        self.proc = subprocess.Popen(args, env=env, stdout=self.log, stderr=self.log)

    def wait_log(self, needle, timeout=30.0, start=0):
        """Wait until the node's log contains `needle` (after byte `start`);
        returns the position after it."""
        t0 = time.monotonic()
        while True:
            text = self.log_path.read_text(errors="replace")
            i = text.find(needle, start)
            if i >= 0:
                return i + len(needle)
            if self.proc.poll() is not None:
                raise AssertionError(f"node exited while waiting for {needle!r}: {text[-3000:]}")
            if time.monotonic() - t0 > timeout:
                raise TimeoutError(f"{needle!r} not in the node log within {timeout} s: {text[-3000:]}")
            time.sleep(0.01)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.log is not subprocess.DEVNULL:
            self.log.close()

    def alive(self):
        return self.proc.poll() is None

    def pid(self):
        return self.proc.pid


class Ros:
    """An rclpy context, node and background executor on one domain."""

    def __init__(self, domain):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node(f"gaitopt_test_{domain}", context=self.context)
        # one thread: rclpy's MultiThreadedExecutor hands every callback to
        # a thread pool, and at the setpoint stream's 500 Hz its threads
        # fight over the GIL until delivery stalls for seconds; callbacks
        # here are short, and service clients wait on futures, not on it
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # shutdown
            pass

    def close(self):
        self.executor.shutdown(timeout_sec=2)
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def domain():
    return next_domain()


@pytest.fixture
def start_node(tmp_path):
    """start_node(domain, params=[...]) -> NodeProcess, stopped after the test."""
    started = []

    def start(domain, params=(), env=None):
        n = NodeProcess(domain, params, log=tmp_path / f"node-{domain}-{len(started)}.log", env=env)
        started.append(n)
        return n

    yield start
    for n in started:
        alive = n.alive() or getattr(n, "expected_exit", False)
        n.stop()
        assert alive, f"gaitopt_node died during the test; log: {n.log_path.read_text()[-3000:]}"


@pytest.fixture
def ros_factory():
    made = []

    def make(domain):
        r = Ros(domain)
        made.append(r)
        return r

    yield make
    for r in made:
        r.close()
