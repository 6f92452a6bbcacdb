#!/usr/bin/env bash
# Speed of the whole pipeline against Blender: a 10 s clip (the speech
# sample repeated) from audio to finished PNG frames at 120 fps with
# headmotion, and the same head, animation and size rendered by Blender's
# Workbench engine (anti-aliasing off) from the exported GLB, in one run.
# Prints both times, frames per second and the ratio. A benchmark, not a test.
#
#     scripts/bench-vs-blender.sh [WIDTHxHEIGHT [SECONDS]]   (default 512x512, 10 s)
#
# HEADMOTION_BIN=path runs that binary instead of building the release one.
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
command -v blender >/dev/null || { echo "bench-vs-blender: blender is not installed (scripts/setup.sh --test-tools)" >&2; exit 2; }
out=out/bench-vs-blender
rm -rf "$out" && mkdir -p "$out"
python3 - "$out/ten.wav" "${2:-10}" <<'PY'
import sys, wave
src = wave.open("assets/sample.wav")
params, data = src.getparams(), src.readframes(src.getnframes())
frames = int(float(sys.argv[2]) * params.framerate)
need = frames * params.sampwidth * params.nchannels
out = wave.open(sys.argv[1], "wb")
out.setparams(params)
out.writeframes((data * (need // len(data) + 1))[:need])
PY
size=${1:-512x512}
case "$size" in
    [0-9]*x[0-9]*) ;;
    *) echo "bench-vs-blender: size \`$size\`: expected WIDTHxHEIGHT" >&2; exit 2 ;;
esac
if [ -n "${HEADMOTION_BIN:-}" ]; then
    bin=$HEADMOTION_BIN
else
    cargo build --release --quiet
    bin=target/release/headmotion
fi
start=$(date +%s.%N)
$bin render "$out/ten.wav" -o "$out/headmotion" --size "$size" --fps 120 -q
end=$(date +%s.%N)
ours=$(echo "$end - $start" | bc -l)
frames=$(ls "$out/headmotion" | wc -l)
$bin export "$out/ten.wav" -o "$out/ten.glb" --fps 120
start=$(date +%s.%N)
log=$(blender -b --factory-startup --python tests/blender/render_animation.py -- \
    "$out/ten.glb" 120 "$size" "$frames" "$out/blender" 2>&1)
end=$(date +%s.%N)
theirs=$(echo "$end - $start" | bc -l)
loop=$(echo "$log" | sed -n 's/^blender-render-seconds //p')
printf 'frames: %d (%s s at 120 fps, %s)\n' "$frames" "${2:-10}" "$size"
printf 'headmotion, audio to PNG files: %.2f s = %.1f frames/s\n' "$ours" "$(echo "$frames / $ours" | bc -l)"
printf 'Blender Workbench, GLB to PNG files: %.2f s in all, %.2f s rendering = %.1f frames/s\n' "$theirs" "$loop" "$(echo "$frames / $loop" | bc -l)"
printf 'ratio: headmotion is %.1fx faster (rendering loop alone: %.1fx)\n' "$(echo "$theirs / $ours" | bc -l)" "$(echo "$loop / $ours" | bc -l)"
