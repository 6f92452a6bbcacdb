#!/usr/bin/env bash
# Makes the bundled speech sample assets/sample.wav with espeak-ng (Debian
# package espeak-ng; speech synthesized by the tool is not a recording of
# anyone). The committed file is what the README's first command renders;
# its words are assets/sample.txt, which scripts/sample.sh passes as --text.
set -euo pipefail
cd "$(dirname "$0")/.."
espeak-ng -v en-us -s 150 -p 45 -w assets/sample.wav -f assets/sample.txt
