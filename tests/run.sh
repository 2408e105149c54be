#!/usr/bin/env bash
# The whole test suite: Rust unit/integration tests, then the Python
# end-to-end suites. Idempotent; safe to run on a fresh machine with Rust and
# Python 3.11 (it creates .venv with the pinned PyPI packages it needs).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test"
cargo test --release --workspace

# == python end-to-end suites (each section sets up what it needs)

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
# needs_kneed: the kneed model arrives with the merge of main; enable then by
# dropping the -m filter.
(cd tests/rclpy && python -m pytest -v -p no:cacheprovider -m "not needs_kneed" .)
echo "rclpy end-to-end: $((SECONDS - rclpy_t0)) s"
