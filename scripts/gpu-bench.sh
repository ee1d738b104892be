#!/usr/bin/env bash
# Builds fiberpencil and runs the full benchmark grid (with the floor and
# the passes' counters) on the machine's Vulkan device, for the embedded
# scene and the thesis-sized synthetic model, refusing to run where the
# figures would not be benchmarks (--check). Writes JSON and markdown into
# results/<device name>/. Pick a device with FIBERPENCIL_DEVICE=name; more
# frames per cell with FRAMES=N (default 20, or auto). Compare two runs
# with: fiberpencil bench-compare A.json B.json
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/fiberpencil
frames=${FRAMES:-20}
probe=$(mktemp -d)
device=$("$bin" render --size 64x64 -o "$probe/probe.png" | sed -n 's/^device: //p')
rm -rf "$probe"
dir="results/$(echo "$device" | tr -cs 'A-Za-z0-9._' '-' | sed 's/-*$//')"
mkdir -p "$dir"
echo "device: $device -> $dir"
for model in embedded thesis-synthetic; do
  args=(--check --floor --counters --frames "$frames" --json "$dir/$model.json" --markdown "$dir/$model.md" --overwrite)
  if [ "$model" = thesis-synthetic ]; then args+=(--model thesis-synthetic); fi
  "$bin" bench "${args[@]}"
done
# Beyond the thesis: every mode, post pass, SSAO variant and G-buffer format, 1 and 4 levels, 7x7.
"$bin" bench --check --counters --frames "$frames" --levels 1,4 --kernels 7 --modes thesis,fused \
  --posts fragment,compute --ssao-variants level,global,off --gbuffers rgba32f,rgba16f \
  --json "$dir/beyond.json" --markdown "$dir/beyond.md" --overwrite
