#!/usr/bin/env bash
# The face stage's speed on one core (issue 21: >= 50x real time): the
# release `synth` of a 64 s take with the phone mouth and with the loudness
# mouth, alternating, pinned to core 0; their difference in CPU time is the
# phone recognition (with its adaptation pass) and the lip sync, and animate
# (brows, blinks, gaze) runs in both. CPU time (user + sys) is printed beside
# the wall time, since on a shared machine the wall time mostly measures
# the load. Then `lipsync-eval` on Keele, also pinned, whose last column is
# the mouth stage's real-time factor by the wall clock. Prints the load
# before and after. A benchmark, not a test. HEADMOTION_BIN overrides the
# binary (default: build the release one).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${HEADMOTION_BIN:-}
if [ -z "$bin" ]; then
  cargo build --release --bin headmotion
  bin=target/release/headmotion
fi
wav=../shared/data/headmotion/beat2/2_scott_0_1_1.wav
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
uptime
for i in 1 2 3 4 5; do
  for mode in phones loudness; do
    /usr/bin/time -f "synth --lip-sync $mode, run $i: wall %e s, user %U s, sys %S s" \
      taskset -c 0 "$bin" synth "$wav" --lip-sync "$mode" -o "$out/$mode.csv" 2>&1 >/dev/null | tail -1
  done
done
uptime
taskset -c 0 "$bin" lipsync-eval ../shared/data/keele --text tests/data/northwind.txt
uptime
