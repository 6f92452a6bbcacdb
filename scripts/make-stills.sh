#!/usr/bin/env bash
# The README's first picture, docs/head-stills.png: eight stills of the
# bundled head at the default 512² (neutral; yaw 30°; yaw −30° with pitch
# 10°; pitch −20° with roll 15°; a smile; a jaw drop with the lips parted;
# a blink; the gaze 25° right and 10° up), scaled to 320² tiles in a 4 × 2
# sheet (by ffmpeg; scripts/setup.sh --test-tools installs it).
#
#     scripts/make-stills.sh [OUT.png]      (default docs/head-stills.png)
#
# HEADMOTION_BIN=path runs that binary instead of building the release one.
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
out=${1:-docs/head-stills.png}
command -v ffmpeg >/dev/null || { echo "make-stills: ffmpeg is not installed (scripts/setup.sh --test-tools)" >&2; exit 2; }
if [ -n "${HEADMOTION_BIN:-}" ]; then
    bin=$HEADMOTION_BIN
else
    cargo build --release --quiet
    bin=target/release/headmotion
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$bin" still -o "$dir/1.png"
"$bin" still -o "$dir/2.png" --yaw 30
"$bin" still -o "$dir/3.png" --yaw -30 --pitch 10
"$bin" still -o "$dir/4.png" --pitch -20 --roll 15
"$bin" still -o "$dir/5.png" --weights AU12_LipCornerPuller_L=0.9,AU12_LipCornerPuller_R=0.9,AU6_CheekRaiser_L=0.5,AU6_CheekRaiser_R=0.5,AU25_LipsPart=1,AU26_JawDrop=0.1
"$bin" still -o "$dir/6.png" --weights AU26_JawDrop=0.5,AU25_LipsPart=1
"$bin" still -o "$dir/7.png" --weights AU45_Blink_L=1,AU45_Blink_R=1
"$bin" still -o "$dir/8.png" --gaze 25,10
ffmpeg -v error -y -start_number 1 -i "$dir/%d.png" \
    -vf "scale=320:320:flags=lanczos,tile=4x2" -frames:v 1 "$dir/sheet.png"
mv "$dir/sheet.png" "$out"
echo "$out"
