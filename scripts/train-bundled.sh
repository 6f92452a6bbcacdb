#!/usr/bin/env bash
# Trains the bundled model assets/model.json on ../shared/data/headmotion
# (see the README for the data's provenance and licences). The structure is
# the paper's (K=16 S=3 M=2 left-to-right); the synthesis defaults stored in
# it are the best measured on leave-one-take-out (key poses at 3/s, no
# per-frame noise; see the README's evaluation table).
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/data/headmotion}
cargo run --release --quiet -- train "$data" -o assets/model.json \
    --clusters 16 --states 3 --mixtures 2 --topology lr \
    --keyframe-rate 3 --noise 0
