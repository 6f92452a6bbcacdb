#!/usr/bin/env bash
# Fuzzes the input readers with cargo-fuzz (libFuzzer), each target for a
# bounded time (default 60 s: scripts/fuzz.sh [SECONDS] [TARGET...]).
# Targets: wav (WAV decoding, and the analysis of short inputs), bvh, csv
# (track CSV, Live Link Face CSV, TRC), model (model files, then a short
# synthesis), rig (glTF/GLB). Seeds come from the repository's assets and
# small generated fixtures. Works on the stable toolchain (no sanitizer:
# Rust code is memory-safe, the point is panics, hangs and blow-ups).
# Prints executions and crashes per target; crash inputs are left in
# fuzz/artifacts/TARGET/ — copy them to tests/fuzz-regressions/TARGET/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(wav bvh csv model rig)
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
corpus=fuzz/corpus
mkdir -p "$corpus"/{wav,bvh,csv,model,rig}
cargo build --release --quiet
bin=target/release/headmotion
# Seeds.
python3 scripts/fuzz-seeds.py "$corpus"
head -c 6000 assets/sample.wav > "$corpus/wav/sample-head.wav"
$bin export assets/sample.wav -o "$corpus/bvh/export.bvh" --fps 10
head -n 40 assets/sample-track.csv > "$corpus/csv/sample-track.csv"
$bin synth assets/sample.wav -o "$corpus/synth-full.csv" --fps 5
head -n 8 "$corpus/synth-full.csv" > "$corpus/csv/synth.csv" && rm "$corpus/synth-full.csv"
cp assets/model.json "$corpus/model/bundled.json"
cp tests/fuzz-regressions/*/* "$corpus"/ 2>/dev/null || true
for t in "${targets[@]}"; do
    for f in tests/fuzz-regressions/"$t"/*; do [ -f "$f" ] && cp "$f" "$corpus/$t/"; done
    log=fuzz/$t.log
    cargo fuzz run -s none --fuzz-dir fuzz "$t" "$corpus/$t" -- \
        -max_total_time="$seconds" -max_len=200000 -timeout=10 -rss_limit_mb=2048 \
        > "$log" 2>&1 || true
    runs=$(grep -oE 'Done [0-9]+ runs' "$log" | grep -oE '[0-9]+' | tail -1 || true)
    crashes=$(ls fuzz/artifacts/"$t" 2>/dev/null | wc -l)
    echo "fuzz $t: ${runs:-?} executions in ${seconds} s, ${crashes} crash/timeout/oom inputs in fuzz/artifacts/$t"
done
