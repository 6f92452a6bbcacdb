#!/usr/bin/env bash
# Animates the bundled speech sample (assets/sample.wav): head motion from
# the bundled model, face from the audio, 512x512 PNG frames at 120 fps in
# out/sample/, and out/sample.mp4 with the audio when ffmpeg is installed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
video=()
command -v ffmpeg >/dev/null && video=(--video out/sample.mp4)
cargo run --release --quiet -- render assets/sample.wav -o out/sample "${video[@]}" "$@"
