#!/usr/bin/env bash
# Builds fiberpencil and runs the full benchmark grid (with the floor) on
# the machine's Vulkan device, for the embedded scene and the
# thesis-sized synthetic model. Writes JSON and markdown into
# results/<device name>/. Pick a device with FIBERPENCIL_DEVICE=name;
# more frames per cell with FRAMES=N (default 20).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/fiberpencil
frames=${FRAMES:-20}
device=$("$bin" render --size 8x8 -o /dev/null --overwrite | sed -n 's/^device: //p')
dir="results/$(echo "$device" | tr -cs 'A-Za-z0-9._' '-' | sed 's/-*$//')"
mkdir -p "$dir"
echo "device: $device -> $dir"
"$bin" bench --floor --frames "$frames" --json "$dir/embedded.json" --markdown "$dir/embedded.md" --overwrite
"$bin" bench --model thesis-synthetic --floor --frames "$frames" --json "$dir/thesis-synthetic.json" --markdown "$dir/thesis-synthetic.md" --overwrite
