#!/usr/bin/env python3
"""Frame-to-frame flicker of turntables (docs/PICTURES.md): the share of
fiber pixels that change by more than 64/255 in some channel between
consecutive frames turning 1 degree a frame, with the pencil's strokes
and with them off (--stroke-pixels 0.01: a sweep of no steps, so the
dots and outlines alone). A fiber pixel is one that is not the background in either frame.

    target/python/bin/python scripts/flicker.py [FIBERPENCIL] [FRAMES]

FIBERPENCIL defaults to target/release/fiberpencil, FRAMES to 24.
"""

import pathlib
import subprocess
import sys
import tempfile

import numpy as np
from PIL import Image

ROOT = pathlib.Path(__file__).resolve().parents[1]
BIN = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "fiberpencil")
FRAMES = int(sys.argv[2]) if len(sys.argv) > 2 else 24
MODELS = {
    "embedded scene (stroke.trk.gz)": [],
    "UKF bundle (ukf_seeds_tc.vtk)": [str(ROOT / "data" / "ukf_seeds_tc.vtk")],
}
STYLES = {"pencil": [], "strokes off": ["--stroke-pixels", "0.01"]}


def flicker(frames):
    """Per pair of consecutive frames, the share of fiber pixels that change by more than 64/255."""
    shares = []
    for a, b in zip(frames, frames[1:]):
        fiber = np.any(a[..., :3] != 255, axis=2) | np.any(b[..., :3] != 255, axis=2)
        changed = np.any(np.abs(a[..., :3].astype(int) - b[..., :3].astype(int)) > 64, axis=2)
        shares.append((changed & fiber).sum() / max(fiber.sum(), 1))
    return np.array(shares)


def turntable(model, style, folder):
    args = [BIN, "render", *model, *style, "--size", "640x480", "--view", "right"]
    args += ["--turntable", f"{FRAMES}:{FRAMES}", "--frames-dir", str(folder)]
    subprocess.run(args, check=True, capture_output=True)
    return [np.asarray(Image.open(folder / f"frame_{i:04}.png").convert("RGBA")) for i in range(1, FRAMES + 1)]


def main():
    print(f"{FRAMES} frames of 640x480, 1 degree a frame, from the right ({BIN})\n")
    print("| model | style | flicker, median (min to max) |")
    print("|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, model in MODELS.items():
            for style, flags in STYLES.items():
                folder = pathlib.Path(tmp) / f"{len(list(pathlib.Path(tmp).iterdir()))}"
                shares = flicker(turntable(model, flags, folder))
                print(f"| {name} | {style} | {np.median(shares):.1%} ({shares.min():.1%} to {shares.max():.1%}) |")


if __name__ == "__main__":
    main()
