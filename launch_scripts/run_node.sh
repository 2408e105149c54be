#!/usr/bin/env bash
# Starts gaitopt_node with config/gaitopt_node.yaml on a machine without ROS,
# from target/release (built if missing). Extra arguments are passed on, e.g.
#   launch_scripts/run_node.sh -p max_concurrent_solves:=4 -r __ns:=/robot
# Environment: ROS_DOMAIN_ID (default 0), GAITOPT_LOOPBACK_ONLY=1 for 127.0.0.1 only,
# CARGO_TARGET_DIR (default target), RUST_LOG.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BIN="${CARGO_TARGET_DIR:-$ROOT/target}/release/gaitopt_node"
if [ ! -x "$BIN" ]; then
  (cd "$ROOT" && cargo build --release --bin gaitopt_node)
fi
export ROS_DISTRO="${ROS_DISTRO:-kilted}"
exec "$BIN" --ros-args --params-file "$ROOT/config/gaitopt_node.yaml" "$@"
