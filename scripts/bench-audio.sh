#!/usr/bin/env bash
# Decode speed and memory per audio format on one hour of speech: makes the
# files from the bundled sample with ffmpeg (in a temporary folder), then
# runs the audio-speed benchmark on each in a fresh process, and `synth`
# on the MP3 for the whole chain's peak memory. A benchmark, not a test.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin headmotion --bin audio-speed
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
src="$dir/hour.wav"
ffmpeg -v error -stream_loop -1 -i assets/sample.wav -t 3600 -c:a pcm_s16le "$src"
ffmpeg -v error -i "$src" "$dir/hour.flac"
ffmpeg -v error -i "$src" -b:a 128k "$dir/hour.mp3"
ffmpeg -v error -i "$src" -c:a libvorbis -q:a 5 "$dir/hour.ogg"
ffmpeg -v error -i "$src" -c:a aac -b:a 128k "$dir/hour.m4a"
ffmpeg -v error -i "$src" "$dir/hour.aiff"
for f in "$src" "$dir"/hour.{flac,mp3,ogg,m4a,aiff}; do
  target/release/audio-speed "$f" | sed "s|$dir/||"
done
/usr/bin/time -f "synth on hour.mp3: %e s, peak RSS %M KiB" \
  target/release/headmotion synth "$dir/hour.mp3" -o /dev/null --head-only
