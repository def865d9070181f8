#!/usr/bin/env bash
# The whole cablespace test suite: unit tests, physics and workspace checks,
# and the command-line tests. Extra arguments go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."

# One optimised build serves the library, the binary and every test.
cargo test --release --no-fail-fast "$@"
