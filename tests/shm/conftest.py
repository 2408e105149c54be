"""Fixtures of the shared-memory end-to-end tests: the real release binaries,
a unique iceoryx2 service name per test, publisher processes that are
always reaped, and an iceoryx2 instance of this session's own.

Isolation: iceoryx2 reads `config/iceoryx2.toml` relative to the working
directory before the user's and the machine's config. The session runs in a
fresh directory whose `config/iceoryx2.toml` sets its own `root-path` and
file `prefix`; every process it starts (gaitopt, the Rust examples, the
Python consumer) and its own in-process nodes inherit that directory, so the
files the tests count are only their own, and a second copy of the suite
(or any other iceoryx2 user on the machine) neither sees nor disturbs them."""

from __future__ import annotations

import glob
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release"
GAITOPT = BIN / "gaitopt"
RUST_CONSUMER = BIN / "examples" / "shm_consumer"
RUST_PUBLISHER = BIN / "examples" / "shm_publisher"
PY_CONSUMER = ROOT / "tools" / "shm_consumer.py"

# the fast fig. 4a case of the issue
FIG4A = ["--intervals", "60", "--starts", "1", "--structure", "s1 d s2 d"]

sys.path.insert(0, str(ROOT / "tools"))

# this session's own iceoryx2 instance (see the module docstring)
ISOLATION_DIR = Path(tempfile.mkdtemp(prefix="gaitopt-shm-"))
IOX2_ROOT = ISOLATION_DIR / "iceoryx2"
IOX2_PREFIX = f"iox2t{os.getpid()}_"
_START_DIR = os.getcwd()


def pytest_sessionstart(session):
    for exe in (GAITOPT, RUST_CONSUMER, RUST_PUBLISHER):
        if not exe.exists():
            raise pytest.UsageError(
                f"{exe} missing: run `cargo build --release --workspace --examples` first (tests/run.sh does)"
            )
    (ISOLATION_DIR / "config").mkdir(parents=True, exist_ok=True)
    (ISOLATION_DIR / "config" / "iceoryx2.toml").write_text(
        f'[global]\nroot-path = "{IOX2_ROOT}/"\nprefix = "{IOX2_PREFIX}"\n'
    )
    os.chdir(ISOLATION_DIR)


def pytest_sessionfinish(session, exitstatus):
    os.chdir(_START_DIR)
    shutil.rmtree(ISOLATION_DIR, ignore_errors=True)
    for f in glob.glob(f"/dev/shm/{IOX2_PREFIX}*"):
        try:
            os.unlink(f)
        except OSError:
            pass


@pytest.fixture
def service(request) -> str:
    """A service name no other test (or parallel run) uses."""
    name = request.node.name.replace("[", "_").replace("]", "")
    return f"gaitopt-pytest/{os.getpid()}/{name}"


def iceoryx2_files() -> dict:
    """Counts of this session's iceoryx2 files: under its root path
    (recursive) and its /dev/shm/<prefix>* segments."""
    tmp = [p for p in glob.glob(f"{IOX2_ROOT}/**", recursive=True) if os.path.isfile(p)]
    shm = glob.glob(f"/dev/shm/{IOX2_PREFIX}*")
    return {"tmp": len(tmp), "shm": len(shm)}


class Proc:
    """A child process whose stdout lines are collected on a thread."""

    def __init__(self, args: list[str]):
        self.args = [str(a) for a in args]
        self.p = subprocess.Popen(
            self.args,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        self.lines: list[str] = []
        self.stderr = ""
        self._cv = threading.Condition()
        self._t = threading.Thread(target=self._read, daemon=True)
        self._t.start()
        self._e = threading.Thread(target=self._read_err, daemon=True)
        self._e.start()

    def _read(self):
        for line in self.p.stdout:
            with self._cv:
                self.lines.append(line.rstrip("\n"))
                self._cv.notify_all()
        with self._cv:
            self._cv.notify_all()

    def _read_err(self):
        self.stderr = self.p.stderr.read()

    def wait_line(self, needle: str, timeout: float = 60.0) -> str:
        """The first stdout line containing `needle` (fails on timeout/exit)."""
        end = time.monotonic() + timeout
        with self._cv:
            while True:
                for line in self.lines:
                    if needle in line:
                        return line
                left = end - time.monotonic()
                if left <= 0 or (self.p.poll() is not None and not self._t.is_alive()):
                    raise AssertionError(
                        f"no `{needle}` from {self.args}: rc={self.p.poll()} "
                        f"stdout={self.lines} stderr={self.stderr}"
                    )
                self._cv.wait(min(left, 0.1))

    def count(self, needle: str) -> int:
        with self._cv:
            return sum(needle in line for line in self.lines)

    def signal(self, sig: int) -> None:
        if self.p.poll() is None:
            os.kill(self.p.pid, sig)

    def wait(self, timeout: float = 30.0) -> int:
        rc = self.p.wait(timeout=timeout)
        self._t.join(timeout=5)
        self._e.join(timeout=5)
        return rc

    def kill(self) -> None:
        if self.p.poll() is None:
            self.p.kill()
        try:
            self.p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass


@pytest.fixture
def procs():
    """Start processes with `procs(args)`; all are SIGTERMed, then SIGKILLed, at the end."""
    started: list[Proc] = []

    def start(args) -> Proc:
        p = Proc(args)
        started.append(p)
        return p

    yield start
    for p in started:
        p.signal(signal.SIGTERM)
    for p in started:
        try:
            p.p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()


def run(args, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(a) for a in args], capture_output=True, text=True, timeout=timeout
    )
