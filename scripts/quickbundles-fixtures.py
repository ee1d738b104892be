#!/usr/bin/env python3
"""Makes tests/data/quickbundles/: streamlines and the bundles dipy's
QuickBundles finds in them, for tests/uncertainty.rs to compare with.

    python3 -m venv /tmp/qb && /tmp/qb/bin/pip install dipy==1.12.1
    /tmp/qb/bin/python scripts/quickbundles-fixtures.py

The streamlines are every eighth fiber of data/stroke.trk.gz (as nibabel
reads it, in RAS+ millimetres) and 1,000 random-walk fibers from a fixed
seed, written as legacy VTK (float32, gzipped) so that fiberpencil reads
exactly the points dipy clustered. For each threshold, labels-<T>mm.txt
holds each streamline's cluster, numbered as dipy numbers them;
distances-10mm.txt each streamline's MDF distance to its cluster's
centroid at 10 mm (the uncertainty fiberpencil computes).
"""
import gzip
import os
import struct

import dipy
import nibabel as nib
import numpy as np
from dipy.segment.clustering import QuickBundles
from dipy.tracking.distances import bundles_distances_mdf
from dipy.tracking.streamline import set_number_of_points

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "data", "quickbundles")

stroke = nib.streamlines.load(os.path.join(HERE, "..", "data", "stroke.trk.gz")).streamlines
lines = [np.asarray(s, dtype=np.float32) for s in stroke[::8]]
rng = np.random.default_rng(7)
for _ in range(1000):
    n = int(rng.integers(2, 30))
    start = rng.uniform(-60, 60, 3)
    steps = rng.normal(0, 1.5, (n, 3)) + rng.normal(0, 1.0, 3)
    lines.append((start + np.cumsum(steps, axis=0)).astype(np.float32))

points = np.concatenate(lines)
body = b"# vtk DataFile Version 3.0\n"
body += f"QuickBundles fixture, dipy {dipy.__version__}\n".encode()
body += b"BINARY\nDATASET POLYDATA\n"
body += f"POINTS {len(points)} float\n".encode() + points.astype(">f4").tobytes() + b"\n"
body += f"LINES {len(lines)} {len(lines) + len(points)}\n".encode()
cells, first = [], 0
for s in lines:
    cells += [len(s)] + list(range(first, first + len(s)))
    first += len(s)
body += np.asarray(cells, dtype=">i4").tobytes() + b"\n"
with gzip.GzipFile(os.path.join(OUT, "streamlines.vtk.gz"), "wb", mtime=0) as f:
    f.write(body)

for threshold in (5, 10, 20):
    clusters = QuickBundles(threshold=float(threshold)).cluster(lines)
    labels = np.empty(len(lines), dtype=np.int64)
    for k, c in enumerate(clusters):
        labels[c.indices] = k
    with open(os.path.join(OUT, f"labels-{threshold}mm.txt"), "w") as f:
        f.write(f"# dipy {dipy.__version__} QuickBundles, MDF_12points, threshold {threshold} mm: "
                f"{len(clusters)} clusters of {len(lines)} streamlines\n")
        f.write("\n".join(str(v) for v in labels) + "\n")
    print(threshold, len(clusters))
    if threshold == 10:
        # fiberpencil's uncertainty (bundle_distance): each streamline's MDF
        # distance, on 12 points, to its cluster's centroid.
        resampled = set_number_of_points(lines, 12)
        distance = np.empty(len(lines))
        for c in clusters:
            centroid = np.asarray(c.centroid, dtype=np.float32)
            for i in c.indices:
                distance[i] = bundles_distances_mdf([resampled[i]], [centroid])[0, 0]
        with open(os.path.join(OUT, "distances-10mm.txt"), "w") as f:
            f.write(f"# dipy {dipy.__version__}: each streamline's MDF distance (12 points) to its "
                    f"cluster's centroid at 10 mm, in mm\n")
            f.write("\n".join(f"{v:.6f}" for v in distance) + "\n")
