#!/usr/bin/env bash
# Fuzzes every loader with cargo-fuzz (libFuzzer), SECONDS each (default
# 180; the targets named after it, or all), seeded with the test files;
# `any` takes any bytes as a file's content, gzip included. Every run
# loads within a memory budget of 256 MiB (each target sets it), and
# libFuzzer's RSS limit is 4 times that,
# the most loading within the budget may take (docs/RELIABILITY.md): a
# target past it is a crash. cargo-fuzz needs nightly features; on a
# stable toolchain RUSTC_BOOTSTRAP=1 allows them.
# Install once: cargo install cargo-fuzz
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-180}
shift || true
targets=${*:-trk tck trx vtk vtp any}
export RUSTC_BOOTSTRAP=1
declare -A seeds=(
  [trk]="tests/data/formats/fibers.trk tests/data/formats/fibers_be.trk"
  [tck]="tests/data/formats/fibers.tck"
  [trx]="tests/data/formats/fibers.trx tests/data/formats/fibers_f16.trx"
  [vtk]="tests/data/formats/fibers_ascii42.vtk tests/data/formats/fibers_binary51.vtk tests/data/formats/fibers_with_vertices.vtk"
  [vtp]="tests/data/formats/fibers_ascii.vtp tests/data/formats/fibers_binary_zlib.vtp tests/data/formats/fibers_appended.vtp tests/data/formats/fibers_appended_zlib.vtp"
  [any]="tests/data/formats/fibers.trk tests/data/formats/fibers.trx tests/data/formats/fibers_binary_zlib.vtp"
)
for target in $targets; do
  mkdir -p "fuzz/corpus/$target"
  cp ${seeds[$target]} "fuzz/corpus/$target/"
  if [ "$target" = any ]; then gzip -c tests/data/formats/fibers.trk > fuzz/corpus/any/fibers.trk.gz; fi
  echo "== $target, $seconds s"
  cargo fuzz run -O "$target" "fuzz/corpus/$target" -- -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=1024 2>&1 | grep -E "^#[0-9]+.*DONE|Done [0-9]+ runs|SUMMARY|panicked|ERROR" || true
done
