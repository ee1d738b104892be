#!/usr/bin/env bash
# Installs what fiberpencil needs on Debian 12, if it is missing: shaderc
# and its static libraries (shaders are compiled at build time), the Vulkan
# loader, Mesa's lavapipe CPU driver and the validation layers (the tests
# turn them on), and for the viewer's tests an X server (Xvfb), a window
# manager (openbox, so that minimising works) and the X libraries winit
# loads, Chromium for the cohort page's browser test, ffmpeg for
# turntables as video, and Python 3 with
# venv for the Python package. Uses sudo unless run as root.
set -euo pipefail
packages=(g++ pkg-config libshaderc-dev glslang-dev spirv-tools python3 python3-venv
          libvulkan1 libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
          xvfb xauth openbox libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon-x11-0
          chromium ffmpeg)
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
# The Python package's tests (tests/python.rs builds the package into it
# and runs pytest): a virtual environment with what they need, pinned.
python=(maturin==1.16.0 pytest==9.2.0 numpy==2.4.6 nibabel==5.5.0 dipy==1.12.1 pillow==13.0.0
        dask==2026.8.0 distributed==2026.8.0)
venv="$(dirname "$0")/../target/python"
if ! [ -f "$venv/requirements.txt" ] || [ "$(cat "$venv/requirements.txt")" != "${python[*]}" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check "${python[@]}"
  echo "${python[*]}" > "$venv/requirements.txt"
fi
