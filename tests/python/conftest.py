"""Fixtures of the Python package's suite: the release CLI to compare with,
and a small, quick problem.

tests/run.sh builds the CLI (cargo build --release --bins) and installs the
wheel into .venv before running this suite; a missing binary or module
fails the suite, never skips it.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
from pathlib import Path
from typing import Any, Dict, List

import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release" / "gaitopt"

#: A quick walk: few intervals and starts, one thread (so that pruning and
#: the order of the starts are the same in both runs).
QUICK = {"speed": 0.4, "stride_length": 1.2, "intervals": 24, "starts": 2}

#: JSON keys that are measured times, different in every run.
TIMES = {"wall_time_s", "total_wall_time_s", "eval_time_s", "linear_solver_time_s", "time_s"}


@pytest.fixture(scope="session")
def cli() -> Path:
    if not BIN.is_file():
        pytest.fail(f"{BIN} missing: cargo build --release --bins (tests/run.sh does)")
    return BIN


def run_cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    p = subprocess.run([str(BIN), *args], capture_output=True, text=True, timeout=900)
    if check and p.returncode != 0:
        raise AssertionError(f"gaitopt {' '.join(args)} exited {p.returncode}: {p.stderr}")
    return p


def cli_json(tmp: Path, *args: str) -> Dict[str, Any]:
    out = tmp / "cli.json"
    run_cli("solve", *args, "--json", str(out), "--quiet")
    return json.loads(out.read_text())


def assert_same(a: Any, b: Any, path: str = "", tol: float = 1e-12) -> List[str]:
    """Every difference between two JSON values beyond `tol` (relative to
    max(1, |x|)), measured times aside; raises listing them."""
    diffs: List[str] = []

    def walk(x: Any, y: Any, where: str) -> None:
        if isinstance(x, dict) and isinstance(y, dict):
            if set(x) != set(y):
                diffs.append(f"{where}: keys {sorted(set(x) ^ set(y))}")
            for k in set(x) & set(y):
                if k not in TIMES:
                    walk(x[k], y[k], f"{where}.{k}")
        elif isinstance(x, list) and isinstance(y, list):
            if len(x) != len(y):
                diffs.append(f"{where}: lengths {len(x)} vs {len(y)}")
            for i, (u, v) in enumerate(zip(x, y)):
                walk(u, v, f"{where}[{i}]")
        elif isinstance(x, (int, float)) and isinstance(y, (int, float)) and not (
            isinstance(x, bool) or isinstance(y, bool)
        ):
            if math.isnan(x) and math.isnan(y):
                return
            if abs(x - y) > tol * max(1.0, abs(x), abs(y)):
                diffs.append(f"{where}: {x!r} vs {y!r}")
        elif x != y:
            diffs.append(f"{where}: {x!r} vs {y!r}")

    walk(a, b, path or "$")
    assert not diffs, "differences:\n" + "\n".join(diffs[:40])
    return diffs


@pytest.fixture(autouse=True)
def _isolated(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # every test in its own temporary working directory
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TMPDIR", str(tmp_path))


def python_env() -> Dict[str, str]:
    env = dict(os.environ)
    env["PYTHONUNBUFFERED"] = "1"
    return env
