"""A private single-node Slurm cluster on localhost for the sweep tests.

Debian's slurm-wlm (22.05) and munge, started by the fixture itself as
/work/shared/slurm-notes.md describes, but fully isolated so another copy of
the suite can run at the same time: its own temp dir for state, spool, logs
and pid files; its own munged (own key, own socket, named in slurm.conf's
AuthInfo); its own cluster name and its own free ports for slurmctld and
slurmd. Every daemon the fixture started is stopped by its pid file at the
end, also when a test fails. Missing packages or a cluster that does not come
up fail the suite loudly; nothing is skipped.

slurmd must run as root (SlurmdUser=root: it switches to the job's user), so
the suite needs root, as CI runs it (.ci/run installs the packages as root).
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
GAITOPT = TARGET / "release" / "gaitopt"
SBATCH_SCRIPT = ROOT / "launch_scripts" / "slurm_sweep.sbatch"
TOOLS = ["munged", "mungekey", "slurmctld", "slurmd", "sbatch", "sinfo", "squeue", "scancel"]


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _stop(pidfile: Path) -> None:
    """Stop the daemon of `pidfile` (SIGTERM, then SIGKILL after 15 s)."""
    try:
        pid = int(pidfile.read_text().strip())
    except (OSError, ValueError):
        return
    if not _pid_alive(pid):
        return
    os.kill(pid, signal.SIGTERM)
    t0 = time.monotonic()
    while _pid_alive(pid) and time.monotonic() - t0 < 15:
        time.sleep(0.1)
    if _pid_alive(pid):
        os.kill(pid, signal.SIGKILL)


def _wait_for(pidfile: Path, what: str, log: Path, timeout: float = 20) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if pidfile.exists() and pidfile.read_text().strip():
            return
        time.sleep(0.1)
    tail = log.read_text(errors="replace")[-2000:] if log.exists() else "(no log)"
    raise RuntimeError(f"{what} did not write {pidfile} within {timeout} s; log:\n{tail}")


class Cluster:
    """A running private cluster: `env` has SLURM_CONF for its clients."""

    def __init__(self, root: Path):
        self.root = root
        self.munge = root / "munge"
        self.pidfiles: list[Path] = []
        self.env = dict(os.environ)
        # a test run from inside another Slurm job or Indexed Job must not
        # inherit that job's shard
        for k in list(self.env):
            if k.startswith("SLURM_") or k in ("JOB_COMPLETION_INDEX", "GAITOPT_SHARD_COUNT"):
                del self.env[k]
        self.env["SLURM_CONF"] = str(root / "slurm.conf")
        self.env["GAITOPT"] = str(GAITOPT)

    def run(self, args, timeout=600, check=True, **kw) -> subprocess.CompletedProcess:
        r = subprocess.run(
            [str(a) for a in args], capture_output=True, text=True, env=self.env, timeout=timeout, **kw
        )
        if check and r.returncode != 0:
            raise RuntimeError(f"{args}: exit {r.returncode}\nstdout:\n{r.stdout}\nstderr:\n{r.stderr}")
        return r

    def start(self) -> None:
        d = self.root
        host = socket.gethostname().split(".")[0]
        self.munge.mkdir(mode=0o755)
        (d / "state").mkdir()
        (d / "spool").mkdir()
        key = self.munge / "munge.key"
        self.run(["mungekey", "--create", f"--keyfile={key}"])
        sock = self.munge / "munge.socket"
        munged_pid = self.munge / "munged.pid"
        self.pidfiles.append(munged_pid)
        # --force: munged as root with its files in a temp dir (it warns)
        self.run(
            [
                "munged",
                "--force",
                f"--socket={sock}",
                f"--key-file={key}",
                f"--pid-file={munged_pid}",
                f"--seed-file={self.munge / 'munged.seed'}",
                f"--log-file={self.munge / 'munged.log'}",
            ]
        )
        _wait_for(munged_pid, "munged", self.munge / "munged.log")
        ctld_port, d_port = _free_port(), _free_port()
        while d_port == ctld_port:
            d_port = _free_port()
        conf = d / "slurm.conf"
        conf.write_text(
            f"""ClusterName=gaitopt{os.getpid()}
SlurmctldHost={host}
SlurmctldPort={ctld_port}
SlurmdPort={d_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={sock}
CredType=cred/munge
StateSaveLocation={d / 'state'}
SlurmdSpoolDir={d / 'spool'}
SlurmctldPidFile={d / 'slurmctld.pid'}
SlurmdPidFile={d / 'slurmd.pid'}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=3600
SlurmctldLogFile={d / 'slurmctld.log'}
SlurmdLogFile={d / 'slurmd.log'}
NodeName={host} CPUs={os.cpu_count()} RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP
"""
        )
        self.pidfiles.append(d / "slurmctld.pid")
        self.run(["slurmctld", "-f", conf])
        _wait_for(d / "slurmctld.pid", "slurmctld", d / "slurmctld.log")
        self.pidfiles.append(d / "slurmd.pid")
        self.run(["slurmd", "-f", conf])
        _wait_for(d / "slurmd.pid", "slurmd", d / "slurmd.log")
        t0 = time.monotonic()
        while True:
            r = self.run(["sinfo", "-h", "-o", "%a %t"], check=False)
            if r.returncode == 0 and r.stdout.split() == ["up", "idle"]:
                break
            if time.monotonic() - t0 > 60:
                log = (d / "slurmctld.log").read_text(errors="replace")[-2000:]
                raise RuntimeError(f"the node did not become idle in 60 s: sinfo {r.stdout!r} {r.stderr!r}\n{log}")
            time.sleep(0.5)

    def stop(self) -> None:
        # cancel whatever of this cluster's jobs a failed test left behind
        if (self.root / "slurmctld.pid").exists():
            r = self.run(["squeue", "-h", "-o", "%i"], check=False, timeout=30)
            ids = r.stdout.split() if r.returncode == 0 else []
            if ids:
                self.run(["scancel", *ids], check=False, timeout=30)
        # slurmd, slurmctld, then munged (reverse start order)
        for p in reversed(self.pidfiles):
            _stop(p)


@pytest.fixture(scope="session")
def cluster():
    missing = [d for d in TOOLS if shutil.which(d) is None]
    if missing:
        raise RuntimeError(f"missing {missing}: apt-get install -y slurm-wlm munge (.ci/run does)")
    if os.geteuid() != 0:
        raise RuntimeError("slurmd must run as root (SlurmdUser=root); run the suite as root, as CI does")
    if not GAITOPT.exists():
        raise RuntimeError(f"{GAITOPT} missing: cargo build --release --bins (tests/run.sh does)")
    root = Path(tempfile.mkdtemp(prefix="gaitopt-slurm-"))
    root.chmod(0o755)
    c = Cluster(root)
    try:
        c.start()
        yield c
    finally:
        c.stop()
        if os.environ.get("GAITOPT_KEEP_SLURM_DIR"):
            print(f"cluster dir kept: {root}")
        else:
            shutil.rmtree(root, ignore_errors=True)
