#!/usr/bin/env python3
"""Writes tests/data/nifti/: small NIfTI volumes written by nibabel, three
of nibabel's own test volumes, and expected.json with what nibabel makes of
each (its affine, shape, data type and the values of a few voxels), for
tests/volume.rs.  Run with nibabel installed (tested with nibabel 5.5.0):

    python3 scripts/nifti-fixtures.py
"""
import json
import os
import shutil

import nibabel as nib
import numpy as np

out = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "nifti")
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(7)


def rotation(axis, degrees):
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    m = np.eye(4)
    i, j = [(1, 2), (0, 2), (0, 1)][axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def save(name, img):
    nib.save(img, os.path.join(out, name))


shape = (5, 6, 7)
ras = np.diag([2.0, 2.5, 3.0, 1.0])
ras[:3, 3] = [-4.0, -7.5, 9.0]
save("ras.nii", nib.Nifti1Image(rng.random(shape, dtype=np.float32) * 100, ras))

lps = np.diag([-1.0, -1.0, 1.5, 1.0])
lps[:3, 3] = [2.0, 3.0, -4.0]
img = nib.Nifti1Image((rng.random(shape) * 1000).astype(np.int16), lps)
img.header.set_slope_inter(0.5, 10.0)
save("lps-scaled.nii.gz", img)

oblique = rotation(2, 30) @ rotation(0, 15) @ np.diag([1.2, 1.0, 0.8, 1.0])
oblique[:3, 3] = [10.0, -20.0, 5.0]
img = nib.Nifti1Image((rng.random(shape) * 255).astype(np.uint8), oblique)
img.header.set_sform(oblique, code=2)
save("oblique-sform.nii", img)

# A qform only, with qfac -1 (a left-handed affine).
flipped = rotation(1, 20) @ np.diag([1.0, 1.0, -2.0, 1.0])
flipped[:3, 3] = [-1.0, 2.0, 3.0]
img = nib.Nifti1Image(rng.random(shape, dtype=np.float32), None)
img.header.set_qform(flipped, code=1)
img.header.set_sform(None, code=0)
save("qform-only.nii", img)

# Neither code: nibabel's base affine.
img = nib.Nifti1Image(rng.random(shape, dtype=np.float32), None)
img.header.set_qform(None, code=0)
img.header.set_sform(None, code=0)
img.header.set_zooms((1.5, 2.0, 2.5))
save("no-affine.nii", img)

hdr = nib.Nifti1Header(endianness=">")
img = nib.Nifti1Image(rng.random(shape).astype(">f8"), ras, header=hdr)
save("big-endian.nii", img)

save("nifti2.nii", nib.Nifti2Image(rng.random(shape).astype(np.float64), oblique))

# Four dimensions (a 4-D series of two volumes).
save("four-d.nii.gz", nib.Nifti1Image(rng.random(shape + (2,), dtype=np.float32), ras))

# nibabel's own test volumes (MIT licence, see LICENSE-nibabel).
data = os.path.join(os.path.dirname(nib.__file__), "tests", "data")
for name in ["anatomical.nii", "example_nifti2.nii.gz", "reoriented_anat_moved.nii"]:
    shutil.copy(os.path.join(data, name), os.path.join(out, name))
licence = os.path.join(os.path.dirname(nib.__file__), "..", f"nibabel-{nib.__version__}.dist-info", "licenses", "COPYING")
if not os.path.exists(licence):
    licence = os.path.join(os.path.dirname(nib.__file__), "..", f"nibabel-{nib.__version__}.dist-info", "COPYING")
if os.path.exists(licence):
    shutil.copy(licence, os.path.join(out, "LICENSE-nibabel"))

expected = {}
for name in sorted(os.listdir(out)):
    if not (name.endswith(".nii") or name.endswith(".nii.gz")):
        continue
    img = nib.load(os.path.join(out, name))
    hdr = img.header
    values = img.get_fdata()
    picks = [tuple(int(rng.integers(0, n)) for n in values.shape[:3]) for _ in range(5)]
    expected[name] = {
        "shape": list(values.shape),
        "affine": img.affine.tolist(),
        "sform_code": int(hdr["sform_code"]),
        "qform_code": int(hdr["qform_code"]),
        "datatype": str(hdr.get_data_dtype().name),
        "voxels": [[list(p), float(values[p] if values.ndim == 3 else values[p + (0,)])] for p in picks],
    }
with open(os.path.join(out, "expected.json"), "w") as f:
    json.dump(expected, f, indent=1)
print("wrote", len(expected), "volumes to", out)
