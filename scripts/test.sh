#!/usr/bin/env bash
# Runs the whole test suite (installing lavapipe first if it is missing).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
cargo test "$@"
