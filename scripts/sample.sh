#!/usr/bin/env bash
# Renders the bundled sample track to out/sample/frame_*.png (120 fps, 512x512).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
cargo run --release --quiet -- render --track assets/sample-track.csv -o out/sample "$@"
