#!/usr/bin/env bash
# fiberpencil's frame against the peer's (VTK 9: 4-sided capped tubes,
# back-face culling, VTK's SSAO pass) on the embedded scene, one after the
# other in one run on this machine's Mesa rasteriser: fiberpencil 1 level,
# 7x7, SSAO on (the thesis's frame) at 1380x900, then the peer's culled
# tubes with and without SSAO, and the ratio of the medians.
#   scripts/peer-vtk.sh PEER_DIR [FRAMES]
# PEER_DIR holds run-vtk.sh (it makes its own venv with VTK from PyPI and
# needs Xvfb). Frames: 20 by default, each waited for (ours: submit to
# fence; VTK's: Render() and glFinish).
set -euo pipefail
cd "$(dirname "$0")/.."
peer=${1:?give the folder of the peer, run-vtk.sh}
frames=${2:-20}
cargo build --release --quiet
out=$(mktemp -d)
target/release/fiberpencil bench --levels 1 --kernels 7 --sizes 1380x900 --frames "$frames" \
  --json "$out/ours.json" > /dev/null
"$peer/run-vtk.sh" "$PWD/data/stroke.trk.gz" 1380x900 "$frames" > "$out/peer.jsonl"
python3 - "$out/ours.json" "$out/peer.jsonl" <<'PY'
import json, sys
ours = json.load(open(sys.argv[1]))
cell = ours["cells"][0]
wall = cell["wall_ms"]["median"]
print(f"fiberpencil {ours['commit']} on {ours['device']['name']}: 1 level 7x7 1380x900, SSAO on: "
      f"{wall:.1f} ms a frame (median, submit to fence), GPU {cell['gpu_ms']['median']:.1f} ms")
for line in open(sys.argv[2]):
    p = json.loads(line)
    print(f"{p['peer']} {p['mode']} {p['size']} on {p['renderer']}: {p['median_ms']:.1f} ms a frame "
          f"({p['triangles']} triangles); fiberpencil / peer = {wall / p['median_ms']:.3f}")
PY
rm -rf "$out"
