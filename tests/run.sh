#!/usr/bin/env bash
# The whole test suite: Rust unit/integration tests, then the Python
# end-to-end suites. Idempotent; safe to run on a fresh machine with Rust and
# Python 3.11 (it creates .venv with the pinned PyPI packages it needs).
#
# Every suite runs, whatever the others did; the failures are listed at the
# end, followed by one line `N passed, N failed` (suites), and the exit code
# is non-zero if any suite failed. A suite whose setup fails (a missing
# python3.11, a broken pip install, a failed build) fails loudly: it is
# counted as failed with "SETUP FAILED", never skipped.
set -uo pipefail
cd "$(dirname "$0")/.."

passed=0
failed=0
failures=()

# run_suite NAME FUNCTION: run FUNCTION in a subshell with `set -e` in force
# (not as an `if` condition, where bash would silently disable `-e`)
run_suite() {
    local name=$1 fn=$2 t0=$SECONDS rc
    echo "== $name"
    (
        set -euo pipefail
        "$fn"
    )
    rc=$?
    if [ "$rc" -eq 0 ]; then
        passed=$((passed + 1))
        echo "== $name: passed ($((SECONDS - t0)) s)"
    else
        failed=$((failed + 1))
        failures+=("$name (exit $rc)")
        echo "== $name: FAILED, exit $rc ($((SECONDS - t0)) s)"
    fi
}

# setup CMD...: a setup step; its failure names itself and fails the suite
setup() {
    "$@" || {
        local rc=$?
        echo "SETUP FAILED (exit $rc): $*" >&2
        return "$rc"
    }
}

suite_cargo() {
    cargo test --release --workspace --no-fail-fast
}

# == shm end-to-end (issue 5)
# iceoryx2 shared-memory output: `gaitopt solve --publish-shm` and the Rust
# examples against tools/shm_consumer.py (PyPI iceoryx2 + numpy), under the
# suite's own iceoryx2 root (tests/shm/conftest.py). Any setup failure fails
# the suite; nothing is skipped.
suite_shm() {
    if [ ! -x .venv/bin/python ]; then
        setup python3.11 -m venv .venv
    fi
    setup .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/shm/requirements.txt
    setup .venv/bin/python -c "import iceoryx2, numpy, pytest" # fail loudly if the install is broken
    setup cargo build --release --workspace --bins --examples
    .venv/bin/python -m pytest tests/shm -q
}

# == sweep tables (issue 8)
# `gaitopt sweep` writes points.parquet (Rust arrow/parquet crates) beside
# points.csv; a pytest reads the Parquet with PyPI pyarrow and checks it
# equals the CSV cell for cell. Any setup failure fails the suite (set -e);
# nothing is skipped.
suite_sweep() {
    if [ ! -x .venv/bin/python ]; then
        setup python3.11 -m venv .venv
    fi
    setup .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/sweep/requirements.txt
    setup .venv/bin/python -c "import pyarrow.parquet, pytest" # fail loudly if the install is broken
    setup cargo build --release --bins
    .venv/bin/python -m pytest tests/sweep -q -p no:cacheprovider
}
# == end sweep tables (issue 8)

# == viewer in a browser (issue 10)
# The HTML gait viewer (`gaitopt view`, `solve --html`, reproduce's
# index.html) in Debian's chromium (.ci/run installs it), driven by PyPI
# Playwright. A missing browser or a broken install fails the suite; nothing
# is skipped. Screenshots go to target/viewer-screenshots/.
suite_viewer() {
    if [ ! -x /usr/bin/chromium ]; then
        echo "SETUP FAILED: /usr/bin/chromium missing: apt-get install -y chromium" >&2
        return 1
    fi
    if [ ! -x .venv/bin/python ]; then
        setup python3.11 -m venv .venv
    fi
    setup .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/viewer/requirements.txt
    setup .venv/bin/python -c "import playwright.sync_api, PIL, pytest" # fail loudly if the install is broken
    setup cargo build --release --bins
    (cd tests/viewer && ../../.venv/bin/python -m pytest -q .)
}
# == end viewer in a browser (issue 10)

# == sweep on a real Slurm (issue 8)
# A private single-node Slurm cluster (Debian's slurm-wlm + munge; .ci/run
# installs them) started by tests/slurm/conftest.py in its own temp dir, with
# its own munged, cluster name and ports, and stopped by pid file at the end.
# `sbatch --array=0-3 --wait` of launch_scripts/slurm_sweep.sbatch, merged,
# must equal the single-process sweep. slurmd runs as root (SlurmdUser=root),
# so the suite needs root, as CI runs it. Missing packages, a non-root run or
# a cluster that does not come up fail the suite; nothing is skipped.
suite_slurm() {
    local tool
    for tool in munged mungekey slurmctld slurmd sbatch sinfo; do
        if ! command -v "$tool" >/dev/null; then
            echo "SETUP FAILED: $tool missing: apt-get install -y slurm-wlm munge" >&2
            return 1
        fi
    done
    if [ "$(id -u)" -ne 0 ]; then
        echo "SETUP FAILED: the Slurm suite runs slurmd, which needs root" >&2
        return 1
    fi
    if [ ! -x .venv/bin/python ]; then
        setup python3.11 -m venv .venv
    fi
    setup .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/slurm/requirements.txt
    setup .venv/bin/python -c "import pytest" # fail loudly if the install is broken
    setup cargo build --release --bins
    (cd tests/slurm && ../../.venv/bin/python -m pytest -q .)
}
# == end sweep on a real Slurm (issue 8)

# == rclpy end-to-end (issue 4)
# A real rclpy client (PyPI ROS 2 Kilted wheels, Fast DDS) against the real
# gaitopt_node on loopback. setup.sh builds .venv and msg/ (gaitopt_msgs); any
# failure there fails the suite, never skips it.
suite_rclpy() {
    setup cargo build --release --bins
    setup tests/rclpy/setup.sh
    # shellcheck disable=SC1091
    setup . target/ros_msgs_install/env.sh
    (cd tests/rclpy && python -m pytest -v -p no:cacheprovider .)
}

run_suite "cargo test" suite_cargo
run_suite "shm end-to-end (issue 5)" suite_shm
run_suite "viewer in a browser (issue 10)" suite_viewer
run_suite "sweep tables (issue 8)" suite_sweep
run_suite "sweep on a real Slurm (issue 8)" suite_slurm
run_suite "rclpy end-to-end (issue 4)" suite_rclpy

echo
echo "== summary"
for f in "${failures[@]+"${failures[@]}"}"; do
    echo "FAILED: $f"
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
