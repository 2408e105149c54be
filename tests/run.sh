#!/usr/bin/env bash
# The whole test suite: Rust unit/integration tests, then the Python
# end-to-end suites. Idempotent; safe to run on a fresh machine with Rust and
# Python 3.11 (it creates .venv with the pinned PyPI packages it needs).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test"
cargo test --release --workspace

# == python end-to-end suites (each section sets up what it needs)
