#!/usr/bin/env bash
# Throughput of `headmotion compare` on 1080p frame folders (a benchmark,
# not a test): a golden folder, an identical copy, and a render with another
# seed (blinks, gaze and the head's noise differ, so most frames differ
# over the head). Prints frames per second for both cases.
#
#   scripts/bench-compare.sh [FRAMES] [RUNS]
#
# HEADMOTION=path picks the binary (default target/release/headmotion);
# BASELINE=path a second binary timed in turn with it (e.g. an older
# build), run for run, so both see the same machine.
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-24}
runs=${2:-3}
bin=${HEADMOTION:-target/release/headmotion}
base=${BASELINE:-}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}
work=target/bench-compare
last=$((frames - 1))
if [ ! -f "$work/golden/frame_$(printf %06d "$last").png" ]; then
  rm -rf "$work"
  mkdir -p "$work"
  "$bin" render assets/sample.wav -o "$work/golden" --size 1920x1080 --fps 24 \
    --frames "0..$last" -q
  "$bin" render assets/sample.wav -o "$work/other" --size 1920x1080 --fps 24 \
    --frames "0..$last" --seed 7 -q
  cp -r "$work/golden" "$work/same"
fi
differ=$("$bin" compare "$work/golden" "$work/other" --json --max-mean 1 --max-p99 1 |
  python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["summary"]["total"]-d["summary"]["identical"])')
echo "$frames frames of 1920x1080; with --seed 7, $differ of them differ; $(nproc) cores"

# Seconds one compare of the two folders takes.
seconds() {
  local b=$1 actual=$2
  local t0 t1
  t0=$(date +%s.%N)
  local rc=0
  "$b" compare "$work/golden" "$work/$actual" --max-mean 1 --max-p99 1 >/dev/null || rc=$?
  if [ "$rc" -gt 1 ]; then echo "compare failed ($rc)" >&2; exit 1; fi
  t1=$(date +%s.%N)
  awk "BEGIN { print $t1 - $t0 }"
}

for case in same other; do
  for r in $(seq "$runs"); do
    s=$(seconds "$bin" "$case")
    printf '%-5s run %d: %-28s %7.2f s  %6.2f frames/s\n' "$case" "$r" "$bin" "$s" \
      "$(awk "BEGIN { print $frames / $s }")"
    if [ -n "$base" ]; then
      s=$(seconds "$base" "$case")
      printf '%-5s run %d: %-28s %7.2f s  %6.2f frames/s\n' "$case" "$r" "$base" "$s" \
        "$(awk "BEGIN { print $frames / $s }")"
    fi
  done
done
