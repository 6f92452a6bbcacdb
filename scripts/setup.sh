#!/usr/bin/env bash
# Installs what headmotion needs at run time on Debian/Ubuntu when it is
# missing: the Vulkan loader and Mesa's software Vulkan driver (lavapipe).
# With --test-tools, also what the optional tests use: Blender with numpy
# (the glTF importer needs it) for the convention cross-checks, ffmpeg
# (and ffprobe) for the video tests, and procps (kill) for the interruption
# test, and openjd-cli (Open Job Description, in a venv at target/tools/)
# for the render-farm template test, usd-core (Pixar's OpenUSD, in the same
# venv) for the USD export test, espeak-ng and pocketsphinx-en-us for
# the lip-sync tests. Those tests skip, saying so, when the tools are
# absent.
set -euo pipefail
cd "$(dirname "$0")/.."
have_lavapipe() {
    # grep without -q reads all of ldconfig's output (with -q, ldconfig can
    # die of SIGPIPE and pipefail reports the pipeline as failed).
    ldconfig -p 2>/dev/null | grep 'libvulkan.so.1' >/dev/null &&
        ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1
}
packages=()
have_lavapipe || packages+=(libvulkan1 mesa-vulkan-drivers)
# The meshopt crate builds meshoptimizer's C++ sources (a C++ compiler
# beside the C one Rust links with).
command -v c++ >/dev/null || packages+=(g++)
if [ "${1:-}" = "--test-tools" ]; then
    command -v blender >/dev/null || packages+=(blender)
    dpkg -s python3-numpy >/dev/null 2>&1 || packages+=(python3-numpy)
    command -v ffmpeg >/dev/null || packages+=(ffmpeg)
    # tests/robustness.rs signals a render with the kill program (procps).
    [ -x /usr/bin/kill ] || [ -x /bin/kill ] || packages+=(procps)
    python3 -c 'import venv, ensurepip' 2>/dev/null || packages+=(python3-venv)
    # tests/lipsync.rs: word-timed test speech, and the Sphinx model the
    # bundled phone files are rebuilt from.
    command -v espeak-ng >/dev/null || packages+=(espeak-ng)
    [ -f /usr/share/pocketsphinx/model/en-us/en-us/mdef ] || packages+=(pocketsphinx-en-us)
fi
if [ "${#packages[@]}" -gt 0 ]; then
    echo "setup: installing ${packages[*]}" >&2
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${packages[@]}" >/dev/null
fi
if [ "${1:-}" = "--test-tools" ] && [ ! -x target/tools/bin/openjd ]; then
    echo "setup: installing openjd-cli into target/tools" >&2
    python3 -m venv target/tools
    target/tools/bin/pip install -q --disable-pip-version-check 'openjd-cli==0.8.0'
fi
if [ "${1:-}" = "--test-tools" ] && ! target/tools/bin/python -c 'import pxr' 2>/dev/null; then
    echo "setup: installing usd-core into target/tools" >&2
    [ -x target/tools/bin/python ] || python3 -m venv target/tools
    target/tools/bin/pip install -q --disable-pip-version-check 'usd-core==26.11'
fi
