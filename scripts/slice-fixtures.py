#!/usr/bin/env python3
"""Writes tests/data/slices/template.json: where nibabel puts a few voxels
of data/MNI152_2009_template.nii.gz on one plane of each orientation
(world millimetres from its affine), their values and how much the 3x3x3
voxels around each vary, within 18 voxels of a point inside the brain,
and the window numpy's percentiles give (2nd and 98th of the voxels that
are not 0), for tests/slices.rs. Run with
nibabel installed (tested with nibabel 5.5.0):

    python3 scripts/slice-fixtures.py
"""
import json
import os

import nibabel as nib
import numpy as np

root = os.path.join(os.path.dirname(__file__), "..")
img = nib.load(os.path.join(root, "data", "MNI152_2009_template.nii.gz"))
data = np.asarray(img.get_fdata(), dtype=np.float64)
lo, hi = np.percentile(data[data != 0], [2, 98])
rng = np.random.default_rng(11)
planes = {"axial": 2, "coronal": 1, "sagittal": 0}
out = {"window": [lo, hi], "planes": {}}
for name, axis in planes.items():
    index = data.shape[axis] // 2 + 5
    points = []
    centre = [96, 110, 100]
    while len(points) < 8:
        ijk = [c + int(rng.integers(-18, 19)) for c in centre]
        ijk[axis] = index
        i, j, k = ijk
        block = data[i - 1:i + 2, j - 1:j + 2, k - 1:k + 2]
        if data[i, j, k] > lo and block.min() > 0:
            world = img.affine @ np.array([i, j, k, 1.0])
            points.append({"voxel": ijk, "world": world[:3].tolist(), "value": float(data[i, j, k]),
                           "spread": float(block.max() - block.min())})
    mm = float((img.affine @ np.array([*(index if a == axis else 0 for a in range(3)), 1.0]))[axis])
    out["planes"][name] = {"mm": mm, "points": points}
path = os.path.join(root, "tests", "data", "slices", "template.json")
with open(path, "w") as f:
    json.dump(out, f, indent=1)
    f.write("\n")
print("wrote", path)
