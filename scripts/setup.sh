#!/usr/bin/env bash
# Installs what headmotion needs at run time on Debian/Ubuntu when it is
# missing: the Vulkan loader and Mesa's software Vulkan driver (lavapipe).
set -euo pipefail
have_lavapipe() {
    ldconfig -p 2>/dev/null | grep -q 'libvulkan.so.1' &&
        ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1
}
if ! have_lavapipe; then
    echo "setup: installing the Vulkan loader and Mesa lavapipe (mesa-vulkan-drivers)" >&2
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq libvulkan1 mesa-vulkan-drivers >/dev/null
fi
