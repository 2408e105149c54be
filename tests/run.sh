#!/usr/bin/env bash
# The whole test suite: Rust unit/integration tests, then the Python
# end-to-end suites, the book and its links, the README's commands and the
# vendored crates' tests. Idempotent; safe to run on a fresh machine with
# Rust, Python 3.11, root and the packages of README.md (it creates .venv
# with the pinned PyPI packages it needs).
#
# Usage: tests/run.sh [SUITE...]   (default: all; names: cargo shm viewer
# sweep python slurm rclpy docs readme vendor)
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

# == cargo test
# The README's quick test command, `cargo test --release`: every crate is a
# default member, so it is the whole workspace (--workspace says so again).
suite_cargo() {
    cargo test --release --workspace --no-fail-fast
}

# == shm end-to-end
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

# == sweep tables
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
# == end sweep tables

# == Python package
# The PyO3 module (crates/python) as a wheel, built the way `pip install .`
# builds it (pyproject.toml's maturin backend; the pinned maturin of .venv,
# so without build isolation, and on PATH for the backend) into
# target/wheels/python, reusing target/. It must be the one abi3 wheel for
# CPython >= 3.9. pip installs it into .venv
# with the pinned packages of tests/python/requirements.txt, and pytest runs
# tests/python against the release CLI: solve equals `gaitopt solve --json`,
# sweep equals points.parquet, bad fields, Ctrl-C in a solve and a sweep,
# the GIL, the README's and the book's examples, and the notebook
# examples/notebook.ipynb executed. Any setup failure fails the suite;
# nothing is skipped.
suite_python() {
    if [ ! -x .venv/bin/python ]; then
        setup python3.11 -m venv .venv
    fi
    setup .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt
    setup .venv/bin/python -c "import maturin, numpy, pandas, pyarrow, nbclient, ipykernel, matplotlib, pytest"
    setup cargo build --release --bins
    rm -rf target/wheels/python
    local t0=$SECONDS
    setup env CARGO_TARGET_DIR="$PWD/target" PATH="$PWD/.venv/bin:$PATH" .venv/bin/python -m pip wheel --quiet \
        --disable-pip-version-check --no-build-isolation --no-deps -w target/wheels/python .
    local wheel
    wheel=$(ls target/wheels/python/gaitopt-*-cp39-abi3-*.whl) || {
        echo "SETUP FAILED: no abi3 wheel for CPython >= 3.9 in target/wheels/python: $(ls target/wheels/python)" >&2
        return 1
    }
    echo "wheel built in $((SECONDS - t0)) s: $wheel ($(du -h "$wheel" | cut -f1))"
    setup .venv/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheel"
    setup .venv/bin/python -c "import gaitopt; print('gaitopt', gaitopt.__version__, gaitopt.__file__)"
    .venv/bin/python -m pytest tests/python -q -p no:cacheprovider -rA
}
# == end Python package

# == viewer in a browser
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
# == end viewer in a browser

# == sweep on a real Slurm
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
# == end sweep on a real Slurm

# == rclpy end-to-end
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

# == the book and its links
# `mdbook build docs` (mdbook, pinned in .ci/run, which installs it), then
# tools/check_links.py: every relative link and #anchor of README.md and of
# docs/**/*.md (as GitHub shows them) and of the built book must resolve.
# A missing mdbook fails the suite; nothing is skipped. A few seconds.
suite_docs() {
    if ! command -v mdbook >/dev/null; then
        echo "SETUP FAILED: mdbook missing: cargo install mdbook --version 0.5.4 --locked --no-default-features --features search" >&2
        return 1
    fi
    mdbook --version
    rm -rf docs/book
    mdbook build docs
    python3 tools/check_links.py --book docs/book
}

# == the README's commands
# tests/readme/run_readme.py runs the README's quickstart, researcher's and
# robot engineer's commands in order in a fresh copy of the repository,
# against the release binaries, with a ROS domain of its own and the node on
# loopback; every process it starts, it stops. The robot path uses the rclpy
# .venv of the rclpy suite (it runs tests/rclpy/setup.sh, as the README says).
suite_readme() {
    setup cargo build --release --bins --examples
    python3 tests/readme/run_readme.py
}

# == the vendored crates' tests
# vendor/rustdds and vendor/ros2-client are excluded from the workspace;
# tests/vendor/run.sh runs their library unit tests in a private network
# namespace (root), since many of them open DDS participants.
suite_vendor() {
    tests/vendor/run.sh
}

suites=(cargo shm viewer sweep python slurm rclpy docs readme vendor)
declare -A titles=(
    [cargo]="cargo test"
    [shm]="shm end-to-end"
    [viewer]="viewer in a browser"
    [sweep]="sweep tables"
    [python]="Python package"
    [slurm]="sweep on a real Slurm"
    [rclpy]="rclpy end-to-end"
    [docs]="the book and its links"
    [readme]="the README's commands"
    [vendor]="the vendored crates' tests"
)
selected=("$@")
[ ${#selected[@]} -gt 0 ] || selected=("${suites[@]}")
for name in "${selected[@]}"; do
    if [ -z "${titles[$name]+x}" ]; then
        echo "unknown suite \`$name\` (suites: ${suites[*]})" >&2
        exit 2
    fi
done
for name in "${suites[@]}"; do
    for want in "${selected[@]}"; do
        if [ "$want" = "$name" ]; then
            run_suite "${titles[$name]}" "suite_$name"
        fi
    done
done

echo
echo "== summary"
for f in "${failures[@]+"${failures[@]}"}"; do
    echo "FAILED: $f"
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
