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
# binary (default: build the release one). HEADMOTION_VS=OTHER_BINARY pairs
# every run with the same run of OTHER_BINARY (an older build), alternating,
# and prints each binary's median phone-minus-loudness difference as a
# real-time factor, and the ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${HEADMOTION_BIN:-}
if [ -z "$bin" ]; then
  cargo build --release --bin headmotion
  bin=target/release/headmotion
fi
vs=${HEADMOTION_VS:-}
bins=("$bin")
if [ -n "$vs" ]; then
  bins=("$vs" "$bin")
fi
wav=../shared/data/headmotion/beat2/2_scott_0_1_1.wav
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
uptime
for i in 1 2 3 4 5; do
  for b in "${bins[@]}"; do
    for mode in phones loudness; do
      /usr/bin/time -f "$b synth --lip-sync $mode, run $i: wall %e s, user %U s, sys %S s" \
        taskset -c 0 "$b" synth "$wav" --lip-sync "$mode" -o "$out/$mode.csv" 2>&1 >/dev/null |
        tail -1 | tee -a "$out/times"
    done
  done
done
uptime
if [ -n "$vs" ]; then
  seconds=$("$bin" info "$wav" | awk '$1 == "duration:" {print $2}')
  # Per run: the CPU time of the phone mouth minus that of the loudness one.
  diffs() {
    awk -v b="$1" '$1 == b {cpu = $(NF - 4) + $(NF - 1); if ($4 == "phones,") p[$6] = cpu; else l[$6] = cpu}
      END {for (r in p) print p[r] - l[r]}' "$out/times" | sort -g
  }
  diffs "$vs" >"$out/diff.old"
  diffs "$bin" >"$out/diff.new"
  median() { awk '{d[NR] = $1} END {print (NR % 2) ? d[(NR + 1) / 2] : (d[NR / 2] + d[NR / 2 + 1]) / 2}' "$1"; }
  for which in old new; do
    name=$([ "$which" = old ] && echo "$vs" || echo "$bin")
    awk -v s="$seconds" -v m="$(median "$out/diff.$which")" -v name="$name" '{d[NR] = $1}
      END {printf "%s: phone minus loudness mouth, median of %d runs %.2f s of CPU for %.1f s: %.0fx real time (runs %.0f-%.0fx)\n",
        name, NR, m, s, s / m, s / d[NR], s / d[1]}' "$out/diff.$which"
  done
  awk -v o="$(median "$out/diff.old")" -v n="$(median "$out/diff.new")" \
    'BEGIN {printf "speed of %s over %s: %.2fx\n", ARGV[1], ARGV[2], o / n; exit}' "$bin" "$vs"
fi
for b in "${bins[@]}"; do
  echo "$b:"
  taskset -c 0 "$b" lipsync-eval ../shared/data/keele --text tests/data/northwind.txt
  uptime
done
