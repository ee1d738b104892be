#!/usr/bin/env bash
# Runs the full benchmark grid on the machine's GPU: sets the machine up
# (scripts/setup-debian.sh on Debian; elsewhere shaderc's and glslang's
# static libraries must be installed, and shaderc-link/ finds what that
# glslang release provides), builds, and refuses to run where the
# figures would not be benchmarks (bench --check: a debug build, the
# validation layer, a CPU device such as lavapipe when the GPU's driver is
# not visible). Times without counters (pipeline-statistics queries can
# serialise passes on a GPU), then collects the counters in runs of their
# own. Writes JSON and markdown into results/<device>-<driver>/, which must
# not exist yet, with the commit, the driver, the warm-up and the GPU's
# clocks where nvidia-smi reports them (run.txt); RESULTS=dir writes under
# dir instead, FIBERPENCIL_BIN=path runs that binary unbuilt (and skips the
# setup). Pick a device with
# FIBERPENCIL_DEVICE=name; more frames per cell with FRAMES=N (default 20,
# or auto); WARMUP=N warm-up frames (default 5), for WARMUP_SECONDS at
# least (default 1: a GPU's clocks take about that to rise). Each grid is
# timed with each frame waited for, pipelined as a viewer runs frames (both
# frame slots busy, --pipelined), and with every pass isolated by a full
# barrier before its timestamp (--isolate-passes), so that per-pass times
# mean the same on every vendor. Compare two runs with:
# fiberpencil bench-compare A.json B.json
set -euo pipefail
cd "$(dirname "$0")/.."
# A binary given (FIBERPENCIL_BIN) was built on a machine already set up.
if [ -z "${FIBERPENCIL_BIN:-}" ] && [ -f /etc/debian_version ] && command -v dpkg-query >/dev/null; then
  scripts/setup-debian.sh
fi
if [ -n "${FIBERPENCIL_BIN:-}" ]; then
  bin=$FIBERPENCIL_BIN
else
  cargo build --release --quiet
  bin=target/release/fiberpencil
fi
frames=${FRAMES:-20}
warmup=${WARMUP:-5}
warmup_s=${WARMUP_SECONDS:-1}
probe=$(mktemp -d)
"$bin" render --size 64x64 -o "$probe/probe.png" > "$probe/out.txt"
device=$(sed -n 's/^device: //p' "$probe/out.txt")
driver=$(sed -n 's/^driver: //p' "$probe/out.txt")
rm -rf "$probe"
dir="${RESULTS:-results}/$(echo "$device-$driver" | tr -cs 'A-Za-z0-9._' '-' | sed 's/-*$//')"
if [ -e "$dir" ]; then
  echo "gpu-bench.sh: $dir exists: move it away (or compare against it) before a new run" >&2
  exit 1
fi
# Refused here (a CPU device, a debug build, the validation layer) before any folder is made.
"$bin" bench --check --levels 1 --kernels 5 --sizes 16x16 --frames 1 --warmup 0 --warmup-seconds "$warmup_s" > /dev/null
mkdir -p "$dir"
{
  echo "commit: $(git rev-parse HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo ' (with changes)')"
  echo "device: $device"
  echo "driver: $driver"
  echo "frames: $frames, warm-up: $warmup frames and $warmup_s s"
  echo "date: $(date -u +%FT%TZ)"
  if command -v nvidia-smi >/dev/null; then
    nvidia-smi --query-gpu=name,driver_version,clocks.gr,clocks.max.gr,clocks.mem,clocks.max.mem,power.draw,temperature.gpu \
      --format=csv
  fi
} > "$dir/run.txt"
echo "device: $device ($driver) -> $dir"
timed=(--check --frames "$frames" --warmup "$warmup" --warmup-seconds "$warmup_s")
for model in embedded thesis-synthetic; do
  extra=()
  if [ "$model" = thesis-synthetic ]; then extra=(--model thesis-synthetic); fi
  "$bin" bench "${timed[@]}" --floor "${extra[@]}" --json "$dir/$model.json" --markdown "$dir/$model.md"
  "$bin" bench "${timed[@]}" --isolate-passes "${extra[@]}" --json "$dir/$model-isolated.json" \
    --markdown "$dir/$model-isolated.md"
  "$bin" bench "${timed[@]}" --pipelined "${extra[@]}" --json "$dir/$model-pipelined.json" \
    --markdown "$dir/$model-pipelined.md"
  # The counters, in a run of their own (its times are not the figures).
  "$bin" bench --check --frames 3 --warmup 1 --counters "${extra[@]}" --json "$dir/$model-counters.json" \
    --markdown "$dir/$model-counters.md"
done
# Beyond the thesis: every mode, post pass, SSAO variant and G-buffer format, 1 and 4 levels, 7x7.
beyond=(--levels 1,4 --kernels 7 --modes thesis,fused --posts fragment,compute --ssao-variants level,global,off
  --gbuffers rgba32f,rgba16f)
"$bin" bench "${timed[@]}" "${beyond[@]}" --json "$dir/beyond.json" --markdown "$dir/beyond.md"
if command -v nvidia-smi >/dev/null; then
  nvidia-smi --query-gpu=clocks.gr,clocks.mem,power.draw,temperature.gpu --format=csv >> "$dir/run.txt"
fi
