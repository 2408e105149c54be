#!/usr/bin/env bash
# The whole test suite: Rust unit/integration tests, then the Python
# end-to-end suites. Idempotent; safe to run on a fresh machine with Rust and
# Python 3.11 (it creates .venv with the pinned PyPI packages it needs).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test"
cargo test --release --workspace

# == python end-to-end suites (each section sets up what it needs)

# == shm end-to-end (issue 5)
# iceoryx2 shared-memory output: `gaitopt solve --publish-shm` and the Rust
# examples against tools/shm_consumer.py (PyPI iceoryx2 + numpy). Any setup
# failure fails the suite (set -e); nothing is skipped.
echo "== shm end-to-end (issue 5)"
if [ ! -x .venv/bin/python ]; then
    python3.11 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/shm/requirements.txt
.venv/bin/python -c "import iceoryx2, numpy, pytest" # fail loudly if the install is broken
cargo build --release --bins --examples
.venv/bin/python -m pytest tests/shm -q
# == end shm end-to-end (issue 5)

# == sweep tables (issue 8)
# `gaitopt sweep` writes points.parquet (Rust arrow/parquet crates) beside
# points.csv; a pytest reads the Parquet with PyPI pyarrow and checks it
# equals the CSV cell for cell. Any setup failure fails the suite (set -e);
# nothing is skipped.
echo "== sweep tables (issue 8)"
if [ ! -x .venv/bin/python ]; then
    python3.11 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/sweep/requirements.txt
.venv/bin/python -c "import pyarrow.parquet, pytest" # fail loudly if the install is broken
cargo build --release --bins
.venv/bin/python -m pytest tests/sweep -q -p no:cacheprovider
# == end sweep tables (issue 8)

# == viewer in a browser (issue 10)
# The HTML gait viewer (`gaitopt view`, `solve --html`, reproduce's
# index.html) in Debian's chromium (.ci/run installs it), driven by PyPI
# Playwright. A missing browser or a broken install fails the suite; nothing
# is skipped. Screenshots go to target/viewer-screenshots/.
echo "== viewer in a browser (issue 10)"
viewer_t0=$SECONDS
if [ ! -x /usr/bin/chromium ]; then
    echo "error: /usr/bin/chromium missing: apt-get install -y chromium" >&2
    exit 1
fi
if [ ! -x .venv/bin/python ]; then
    python3.11 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/viewer/requirements.txt
.venv/bin/python -c "import playwright.sync_api, PIL, pytest" # fail loudly if the install is broken
cargo build --release --bins
(cd tests/viewer && ../../.venv/bin/python -m pytest -q .)
echo "viewer in a browser: $((SECONDS - viewer_t0)) s"
# == end viewer in a browser (issue 10)

# == rclpy end-to-end (issue 4)
# A real rclpy client (PyPI ROS 2 Kilted wheels, Fast DDS) against the real
# gaitopt_node on loopback. setup.sh builds .venv and msg/ (gaitopt_msgs); any
# failure there fails the suite, never skips it.
echo "== rclpy end-to-end (issue 4)"
rclpy_t0=$SECONDS
cargo build --release --bins
tests/rclpy/setup.sh
# shellcheck disable=SC1091
. target/ros_msgs_install/env.sh
(cd tests/rclpy && python -m pytest -v -p no:cacheprovider .)
echo "rclpy end-to-end: $((SECONDS - rclpy_t0)) s"
