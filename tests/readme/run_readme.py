#!/usr/bin/env python3
"""Run README.md's commands, in order, in a fresh copy of the repository.

What runs. Every fenced code block of README.md that follows an HTML comment
``<!-- readme-test: PATH -->`` belongs to PATH: ``quickstart`` (the first
block), ``researcher`` and ``robot`` (the two paths). The paths run in that
order, each as one bash script (``set -euo pipefail``) made of its blocks in
README order, so that a process one block starts in the background (``&``)
is still there in the next and ``$!`` still names it. A ``python`` block
becomes ``python - <<'EOF' … EOF`` in that script: the shell's ``python``,
which is the rclpy ``.venv``'s after ``. target/ros_msgs_install/env.sh``.

Where. In a temporary directory holding the repository's files as a fresh
clone has them (``git ls-files``, with their working-tree contents), plus
build caches, so that nothing is built twice:

- ``target/release`` is a symlink to the repository's ``target/release``,
  and it is first on PATH: ``gaitopt`` is the release binary the suite built.
- ``cargo SUB …`` runs as ``cargo SUB --manifest-path REPO/Cargo.toml …``:
  the same sources, built into the repository's warm ``target/`` (in the
  copy, cargo would see new package paths and rebuild the workspace).
- ``.venv`` is a symlink to the repository's and ``target/ros_msgs_install``
  a copy of it, when they exist (``tests/rclpy/setup.sh``, the rclpy suite):
  the README's ``tests/rclpy/setup.sh`` then finds them current and only
  rewrites ``env.sh`` in the copy. Without them it builds them in the copy
  (minutes, about 1 GB).
- ``config/iceoryx2.toml`` in the copy gives iceoryx2 a root of this run's
  own (as the Shared memory chapter describes), so other iceoryx2 users on
  the machine neither see nor disturb it.
- ``ROS_DOMAIN_ID`` is a value of this run's own and
  ``GAITOPT_LOOPBACK_ONLY=1``: the node is reachable from this machine only,
  and other nodes on it do not answer.

Not run: the quickstart's two test commands, ``cargo test --release`` and
``tests/run.sh`` (this test is one of the suites of ``tests/run.sh``, and
``cargo test`` is another). Instead it checks that ``.ci/run`` runs
``tests/run.sh`` and that ``tests/run.sh`` runs ``cargo test --release``.

After each path the files the README says its steps write must exist, and
every process the path started is stopped (its process group: SIGTERM, then
SIGKILL after 10 s); one still running when the script ended is reported.

Usage: tests/readme/run_readme.py [--keep] [PATH...]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
PATHS = ["quickstart", "researcher", "robot"]
# the test commands of the quickstart, checked rather than run
TEST_COMMANDS = {"cargo test --release", "tests/run.sh"}
# what each path must leave behind (relative to the copy)
EXPECTED_FILES = {
    "quickstart": ["out/fig04a/gait.json", "out/fig04a/gait.csv", "out/fig04a/gait.svg", "out/fig04a/gait.html"],
    "researcher": [
        "out/walk/gait.json", "out/walk.html", "out/run.html", "out/kneed.json", "out/kneed.html",
        "out/figures/summary.md", "out/figures/index.html", "out/cw/points.csv", "out/cw/map.html",
    ],
    "robot": ["out/robot/gait.json", "out/lib.json"],
}
# what each path's output must say (the README's comments promise it)
EXPECTED_OUTPUT = {
    "robot": ["converged"],
}
TIME_LIMIT_S = {"quickstart": 900, "researcher": 900, "robot": 900}

MARK = re.compile(r"^<!--\s*readme-test:\s*([a-z-]+)\s*-->\s*$")
FENCE = re.compile(r"^(```+)\s*([A-Za-z0-9_-]*)")


def blocks(text: str) -> dict[str, list[tuple[int, str, str]]]:
    """PATH -> [(line, language, body)] of the marked blocks, in order."""
    out: dict[str, list[tuple[int, str, str]]] = {}
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        m = MARK.match(lines[i])
        if not m:
            i += 1
            continue
        path = m.group(1)
        j = i + 1
        while j < len(lines) and not lines[j].strip():
            j += 1
        f = FENCE.match(lines[j]) if j < len(lines) else None
        if not f:
            sys.exit(f"README.md:{i + 1}: `readme-test: {path}` is not followed by a fenced code block")
        fence, lang = f.group(1), f.group(2) or "sh"
        k = j + 1
        while k < len(lines) and not lines[k].startswith(fence):
            k += 1
        out.setdefault(path, []).append((j + 1, lang, "\n".join(lines[j + 1 : k])))
        i = k + 1
    return out


CARGO = re.compile(r"^(\s*)cargo\s+([a-z-]+)\b")


def script(path: str, bl: list[tuple[int, str, str]]) -> str:
    parts = ["set -euo pipefail", "set -x"]
    for line, lang, body in bl:
        parts.append(f"# --- README.md:{line} ({lang})")
        if lang in ("sh", "bash", "console", "shell"):
            for cmd in body.splitlines():
                bare = cmd.split("#", 1)[0].strip()
                if path == "quickstart" and bare in TEST_COMMANDS:
                    parts.append(f"# not run here (checked instead): {bare}")
                    continue
                parts.append(CARGO.sub(r'\1cargo \2 --manifest-path "$GAITOPT_REPO/Cargo.toml"', cmd))
        elif lang == "python":
            parts.append("python - <<'README_PY'\n" + body + "\nREADME_PY")
        else:
            sys.exit(f"README.md:{line}: a readme-test block of language `{lang}` cannot be run")
    return "\n".join(parts) + "\n"


def fresh_copy(dst: Path) -> None:
    files = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT, check=True, capture_output=True,
    ).stdout.split(b"\0")
    for f in files:
        if not f:
            continue
        rel = f.decode()
        src = ROOT / rel
        if not src.exists() and not src.is_symlink():
            continue  # deleted in the working tree
        d = dst / rel
        d.parent.mkdir(parents=True, exist_ok=True)
        if src.is_symlink():
            os.symlink(os.readlink(src), d)
        else:
            shutil.copy2(src, d)
    (dst / "target").mkdir()
    os.symlink(ROOT / "target" / "release", dst / "target" / "release")
    if (ROOT / ".venv" / "bin" / "python").exists():
        os.symlink(ROOT / ".venv", dst / ".venv")
    if (ROOT / "target" / "ros_msgs_install").is_dir():
        shutil.copytree(ROOT / "target" / "ros_msgs_install", dst / "target" / "ros_msgs_install", symlinks=True)
    iox = dst / "target" / "iceoryx2"
    iox.mkdir()
    (dst / "config" / "iceoryx2.toml").write_text(
        f'[global]\nroot-path = "{iox}/"\nprefix = "readme{os.getpid()}_"\n'
    )


def group_members(pgid: int) -> list[str]:
    """Live (not zombie) processes of the process group, as `pid command`."""
    ps = subprocess.run(["ps", "-e", "-o", "pid=,pgid=,stat=,args="], capture_output=True, text=True).stdout
    out = []
    for line in ps.splitlines():
        f = line.split(None, 3)
        if len(f) >= 3 and f[1] == str(pgid) and not f[2].startswith("Z"):
            out.append(f"{f[0]} {f[3] if len(f) > 3 else ''}".strip())
    return out


def stop_group(pgid: int) -> list[str]:
    """Stop every process of the group; return those that were still running."""
    left = group_members(pgid)
    for sig in (signal.SIGTERM, signal.SIGKILL):
        if not group_members(pgid):
            break
        try:
            os.killpg(pgid, sig)
        except ProcessLookupError:
            break
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and group_members(pgid):
            time.sleep(0.2)
    return left


def run_path(path: str, text: str, copy: Path, env: dict[str, str]) -> tuple[bool, str]:
    log = copy / "target" / f"readme-{path}.log"
    with open(log, "w") as out:
        p = subprocess.Popen(["bash", "-c", text], cwd=copy, env=env, stdout=out, stderr=subprocess.STDOUT,
                             stdin=subprocess.DEVNULL, start_new_session=True)
        try:
            rc = p.wait(timeout=TIME_LIMIT_S[path])
        except subprocess.TimeoutExpired:
            rc = None
        left = stop_group(p.pid)
        if rc is None:
            p.wait()
    output = log.read_text(errors="replace")
    problems = []
    if rc is None:
        problems.append(f"did not finish within {TIME_LIMIT_S[path]} s")
    elif rc != 0:
        problems.append(f"exit code {rc}")
    for f in EXPECTED_FILES.get(path, []):
        if not (copy / f).exists():
            problems.append(f"{f} was not written")
    for s in EXPECTED_OUTPUT.get(path, []):
        if s not in output:
            problems.append(f"the output does not say `{s}`")
    if left and rc is not None:
        problems.append("left running at the end (stopped now): " + "; ".join(left))
    return not problems, output + ("\n".join(["", "PROBLEMS:"] + problems) if problems else "")


def check_test_commands() -> list[str]:
    errs = []
    ci = (ROOT / ".ci" / "run").read_text()
    if not re.search(r"^\s*tests/run\.sh\b", ci, re.M):
        errs.append(".ci/run does not run tests/run.sh, the README's test command")
    if "cargo test --release" not in (ROOT / "tests" / "run.sh").read_text():
        errs.append("tests/run.sh does not run `cargo test --release`, the README's quick test command")
    return errs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="*", default=PATHS, help="paths to run (default: all, in order)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary copy")
    args = ap.parse_args()

    found = blocks(README.read_text())
    unknown = set(found) - set(PATHS)
    if unknown:
        print(f"FAILED: README.md marks blocks for unknown paths {sorted(unknown)}")
        return 1
    missing = [p for p in PATHS if p not in found]
    if missing:
        print(f"FAILED: README.md has no readme-test blocks for {missing}")
        return 1
    quick = [c.split("#", 1)[0].strip() for c in found["quickstart"][0][2].splitlines()]
    for c in TEST_COMMANDS:
        if c not in quick:
            print(f"FAILED: the quickstart block no longer has the test command `{c}`")
            return 1
    errs = check_test_commands()

    binary = ROOT / "target" / "release" / "gaitopt"
    if not binary.exists():
        print("SETUP FAILED: target/release/gaitopt is missing: cargo build --release --bins")
        return 1

    tmp = Path(tempfile.mkdtemp(prefix="gaitopt-readme-"))
    copy = tmp / "gaitopt"
    copy.mkdir()
    passed = failed = 0
    try:
        fresh_copy(copy)
        env = dict(os.environ)
        env["PATH"] = f"{copy / 'target' / 'release'}:{env.get('PATH', '')}"
        env["GAITOPT_REPO"] = str(ROOT)
        env["ROS_DOMAIN_ID"] = str(200 + os.getpid() % 30)  # 200..229: clear of the default 0 and of the rclpy suite's 60 on
        env["GAITOPT_LOOPBACK_ONLY"] = "1"
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        env.pop("NO_COLOR", None)
        for path in args.paths:
            if path not in found:
                print(f"FAILED: no path `{path}` in README.md")
                failed += 1
                continue
            t0 = time.monotonic()
            ok, output = run_path(path, script(path, found[path]), copy, env)
            dt = time.monotonic() - t0
            print(f"== README {path}: {'passed' if ok else 'FAILED'} ({dt:.0f} s, {len(found[path])} blocks)")
            if not ok:
                print(output[-6000:])
                failed += 1
            else:
                passed += 1
        for e in errs:
            print(f"FAILED: {e}")
            failed += 1
    finally:
        if args.keep:
            print(f"kept {copy}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
