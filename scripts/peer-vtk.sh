#!/usr/bin/env bash
# fiberpencil's frame against the peer's on the embedded scene's fibers,
# in one run on this machine's Mesa rasteriser: fiberpencil (1 level, 7x7,
# SSAO on; the thesis style in thesis mode and the pencil style in fused
# mode, its own, each with sided and round tubes),
# then every configuration the peer's script runs (VTK 9: culled 4-sided
# tubes and its tube impostors, each with and without its SSAO pass), then
# fiberpencil again, so that the peer is bracketed by two runs of ours; at
# 500x500 and 1380x900. Prints each median and the ratios of ours (the
# mean of the two runs' medians) to the peer's fastest with SSAO and to its
# culled tubes with SSAO.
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
trap 'rm -rf "$out"' EXIT
ours() {
  # Each style in its own mode: the thesis's passes, the pencil style's fused frame.
  for style in thesis:thesis pencil:fused; do
    target/release/fiberpencil bench --style "${style%:*}" --modes "${style#*:}" --levels 1 --kernels 7 \
      --sizes 500x500,1380x900 --tubes sided,round --frames "$frames" --json "$out/${style%:*}-$1.json" > /dev/null
  done
}
ours 1
"$peer/run-vtk.sh" "$PWD/data/stroke.trk.gz" "500x500 1380x900" "$frames" > "$out/peer.jsonl"
ours 2
python3 - "$out" <<'PY'
import json, os, statistics, sys
out = sys.argv[1]
runs = {}
for style in ("thesis", "pencil"):
    for run in (1, 2):
        r = json.load(open(os.path.join(out, f"{style}-{run}.json")))
        device, commit = r["device"]["name"], r["commit"]
        for c in r["cells"]:
            key = (style, c["tubes"], f"{c['width']}x{c['height']}")
            runs.setdefault(key, []).append(c["wall_ms"]["median"])
peers = [json.loads(line) for line in open(os.path.join(out, "peer.jsonl"))]
print(f"fiberpencil {commit} on {device}; the peer on {peers[0]['renderer']}")
print("| size | configuration | median ms a frame | ours / fastest peer with SSAO | ours / peer's culled tubes with SSAO |")
print("|---|---|---|---|---|")
for size in ("500x500", "1380x900"):
    mine = {k: v for k, v in runs.items() if k[2] == size}
    theirs = [p for p in peers if p["size"] == size]
    ssao = [p for p in theirs if "ssao" in p["mode"]]
    fastest = min(p["median_ms"] for p in ssao)
    tubes = next(p["median_ms"] for p in ssao if p["mode"].startswith("tubes4"))
    for (style, kind, _), walls in sorted(mine.items()):
        ms = statistics.mean(walls)
        runs_ms = " and ".join(f"{w:.0f}" for w in walls)
        print(f"| {size} | fiberpencil {style}, {kind} tubes | {ms:.1f} ({runs_ms}) | {ms / fastest:.3f} | {ms / tubes:.3f} |")
    for p in theirs:
        print(f"| {size} | {p['peer']} {p['mode']} ({p['triangles']} triangles) | {p['median_ms']:.1f} | | |")
PY
