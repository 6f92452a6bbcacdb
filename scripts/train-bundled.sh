#!/usr/bin/env bash
# Trains the bundled model assets/model.json on ../shared/data/headmotion
# (see the README for the data's provenance and licences). The structure is
# the paper's (K=16 S=3 M=2 left-to-right); synthesis by motion units (real
# motion windows from the training takes), with the paper's smoothing
# values (key poses 6/s, noise ±0.2°) kept for `--method paper`. Two
# styles: `calm` (the stillest speakers: an iPhone capture, a TV interview,
# two lectures) and `lively` (the BEAT2 mocap monologue and the speeches
# with the most head motion). BVH heads are taken relative to the chest.
# Training also measures each capture type (optical, video, phone) for the
# calibration and the nod layer (docs/MOTION.md).
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/data/headmotion}
cargo run --release --quiet -- train "$data" -o assets/model.json \
    --clusters 16 --states 3 --mixtures 2 --topology lr \
    --method units --keyframe-rate 6 --noise 0.2 \
    --define-style calm=livelinkface,styletalk/KristiNoem,styletalk/andrew,styletalk/feifeili_clip3 \
    --define-style lively=beat2,styletalk/Obama,styletalk/reagan,styletalk/feifeili_clip1,styletalk/feifeili_clip2
