#!/usr/bin/env bash
# Installs what fiberpencil needs on Debian 12, if it is missing: shaderc
# and its static libraries (shaders are compiled at build time), the Vulkan
# loader, Mesa's lavapipe CPU driver and the validation layers (the tests
# turn them on), and for the viewer's tests an X server (Xvfb), a window
# manager (openbox, so that minimising works) and the X libraries winit
# loads. Uses sudo unless run as root.
set -euo pipefail
packages=(g++ pkg-config libshaderc-dev glslang-dev spirv-tools
          libvulkan1 libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
          xvfb xauth openbox libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon-x11-0)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
if ! command -v cargo >/dev/null; then
  echo "setup-debian.sh: cargo was not found: install a stable Rust toolchain (with rustup) first" >&2
  exit 1
fi
