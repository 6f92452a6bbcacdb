#!/usr/bin/env bash
# Makes the bundled speech sample assets/sample.wav with espeak-ng (Debian
# package espeak-ng; speech synthesized by the tool is not a recording of
# anyone). The committed file is what the README's first command renders.
set -euo pipefail
cd "$(dirname "$0")/.."
espeak-ng -v en-us -s 150 -p 45 -w assets/sample.wav \
    "Here is the dialogue track. Give me a clip with natural head motion, and a mouth that follows every word."
