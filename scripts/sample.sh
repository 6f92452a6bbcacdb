#!/usr/bin/env bash
# Animates the bundled speech sample (assets/sample.wav): head motion from
# the bundled model, face from the audio and its words (assets/sample.txt,
# aligned to the sound so the lips say them), 512x512 PNG frames at 120 fps in
# out/sample/, and out/sample.mp4 with the audio when ffmpeg is installed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
if [ ! -x target/release/headmotion ]; then
  echo "sample: building headmotion (the first build takes about 4 to 5 minutes on 2 cores; cargo shows its progress)" >&2
fi
cargo build --release --bin headmotion
video=()
command -v ffmpeg >/dev/null && video=(--video out/sample.mp4)
target/release/headmotion render assets/sample.wav --text assets/sample.txt -o out/sample "${video[@]}" "$@"
