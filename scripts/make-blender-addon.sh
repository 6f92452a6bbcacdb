#!/usr/bin/env bash
# Packs the Blender add-on (integrations/blender/headmotion_blender/) into
# target/headmotion_blender.zip, the file Blender's Preferences > Add-ons >
# Install... takes. Python's zipfile writes it, so no zip tool is needed.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-target/headmotion_blender.zip}"
mkdir -p "$(dirname "$out")"
python3 - "$out" <<'PY'
import os, sys, zipfile
out = sys.argv[1]
src = "integrations/blender"
tmp = out + ".tmp"
with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
    for root, dirs, files in os.walk(os.path.join(src, "headmotion_blender")):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for f in sorted(files):
            if f.endswith(".pyc"):
                continue
            path = os.path.join(root, f)
            z.write(path, os.path.relpath(path, src))
os.replace(tmp, out)
print(out)
PY
