#!/usr/bin/env bash
# The pitch tracker under other recording conditions: makes filtered copies
# of the Keele corpus with ffmpeg in a scratch folder and prints
# `headmotion pitch-eval`'s summary rows (GPE, VDE, FFE for the tuning,
# held-out and all speakers) per condition. A measurement, not a test.
#
#   scripts/pitch-conditions.sh [CONDITION...] [-- PITCH-EVAL ARGS...]
#
# Conditions (default: clean hp300 noise20):
#   clean    the recordings as they are
#   hp300    300 Hz high-pass, 2 poles (telephone band's low edge)
#   noise20  white noise 20 dB below the active speech level (ITU-T P.56,
#            scripts/active-level.py), a fixed seed per file; noiseNN for
#            NN dB
#   hp100    100 Hz high-pass (rumble filter)
#   treble   10 dB less treble above 3 kHz (high shelf)
#   44k      resampled to 44.1 kHz
# Arguments after `--` go to pitch-eval (e.g. --cross-validate, or
# --pitch voicing_cue_weight=0).
# Environment: HEADMOTION (the binary; default target/release/headmotion,
# built if missing), KEELE (default ../shared/data/keele), PITCH_SCRATCH
# (where the copies are kept between runs; default a temporary folder,
# removed at the end).
set -euo pipefail
cd "$(dirname "$0")/.."
keele=${KEELE:-../shared/data/keele}
bin=${HEADMOTION:-target/release/headmotion}
if [[ ! -x $bin ]]; then
  cargo build --release --bin headmotion
fi
conditions=()
while [[ $# -gt 0 && $1 != -- ]]; do
  conditions+=("$1")
  shift
done
[[ ${1:-} == -- ]] && shift
[[ ${#conditions[@]} -eq 0 ]] && conditions=(clean hp300 noise20)
if [[ -n ${PITCH_SCRATCH:-} ]]; then
  scratch=$PITCH_SCRATCH
  mkdir -p "$scratch"
else
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
fi

# make_copies CONDITION: fills $scratch/CONDITION with the filtered copies (kept
# when already complete).
make_copies() {
  local c=$1 dir=$scratch/$1
  [[ -f $dir/.complete ]] && return
  rm -rf "$dir"
  mkdir -p "$dir"
  local seed=1
  for wav in "$keele"/*.wav; do
    local stem out
    stem=$(basename "$wav" .wav)
    out=$dir/$stem.wav
    cp "$keele/$stem.f0.csv" "$dir/"
    case $c in
      clean) cp "$wav" "$out" ;;
      hp300) ffmpeg -v error -i "$wav" -af highpass=f=300:p=2 -c:a pcm_s16le "$out" ;;
      hp100) ffmpeg -v error -i "$wav" -af highpass=f=100:p=2 -c:a pcm_s16le "$out" ;;
      treble) ffmpeg -v error -i "$wav" -af treble=g=-10:f=3000 -c:a pcm_s16le "$out" ;;
      44k) ffmpeg -v error -i "$wav" -af aresample=44100 -c:a pcm_s16le "$out" ;;
      noise[0-9]*)
        local level rate amplitude
        level=$(python3 scripts/active-level.py "$wav")
        rate=$(ffprobe -v error -show_entries stream=sample_rate -of csv=p=0 "$wav")
        # Uniform white noise in [-a, a] has RMS a/sqrt(3).
        amplitude=$(python3 -c "print(3 ** 0.5 * 10 ** (($level - ${c#noise}) / 20))")
        ffmpeg -v error -i "$wav" \
          -f lavfi -i "anoisesrc=r=$rate:c=white:a=$amplitude:s=$seed" \
          -filter_complex "[0:a][1:a]amix=inputs=2:duration=first:normalize=0" \
          -c:a pcm_f32le "$out"
        ;;
      *) echo "unknown condition $c" >&2; exit 2 ;;
    esac
    seed=$((seed + 1))
  done
  touch "$dir/.complete"
}

echo "| condition | set | frames | GPE % | VDE % (missed + false) | FFE % |"
echo "|---|---|---|---|---|---|"
for c in "${conditions[@]}"; do
  make_copies "$c"
  table=$("$bin" pitch-eval "$scratch/$c" "$@")
  grep -E '^\| \*\*|^speed' <<<"$table" |
    sed -e "s/^| \*\*\([^*]*\)\*\*/| $c | \1/" -e "s/^speed/  speed ($c)/" || true
done
