#!/usr/bin/env python3
"""Writes the same small set of fibers in every format fiberpencil reads,
with the formats' own reference tools, into tests/data/formats/:

- nibabel 5.5 (TrackVis .trk, MRtrix .tck), trx-python 0.6 (.trx, zip and
  folder), VTK 9.7 (legacy .vtk ASCII/BINARY 4.2 and 5.1, XML .vtp ascii,
  binary, appended, zlib);
- by hand, where no tool here writes them: the .tsf scalars (MRtrix's
  documented layout) and a big-endian .trk (the little-endian one with every
  field byte-swapped).

truth.json holds the fibers in world millimetres (RAS+) with their
per-point scalar "fa" and per-fiber scalar "confidence".
Run: pip install nibabel==5.5.0 trx-python==0.6 vtk==9.7.2 && python3 scripts/make-test-fibers.py
"""
import json
import os
import shutil
import struct
import zipfile

import nibabel as nib
import numpy as np
import trx.trx_file_memmap as tmm
import vtk
from vtk.util import numpy_support

OUT = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "formats")
os.makedirs(OUT, exist_ok=True)

rng = np.random.default_rng(7)
counts = [2, 5, 17, 40, 3, 9, 30]
fibers, fa = [], []
for i, n in enumerate(counts):
    t = np.linspace(0.0, 1.0, n)
    start = rng.uniform(-60, 60, 3)
    bend = rng.uniform(-30, 30, 3)
    direction = rng.normal(size=3)
    direction *= 80.0 / np.linalg.norm(direction)
    pts = start + np.outer(t, direction) + np.outer(np.sin(np.pi * t), bend)
    fibers.append(pts.astype(np.float32))
    fa.append(rng.uniform(0.1, 0.9, n).astype(np.float32))
confidence = rng.uniform(0, 1, len(counts)).astype(np.float32)
groups = {"left": np.array([0, 1, 2], np.uint32), "right": np.array([3, 4, 5, 6], np.uint32)}

with open(os.path.join(OUT, "truth.json"), "w") as f:
    json.dump({"points": np.concatenate(fibers).tolist(), "counts": counts,
               "fa": np.concatenate(fa).tolist(), "confidence": confidence.tolist(),
               "groups": {k: v.tolist() for k, v in groups.items()}}, f)

# A voxel grid with 2 mm voxels, flipped in x, shifted: the readers must apply it.
affine = np.array([[-2.0, 0, 0, 90], [0, 2.0, 0, -126], [0, 0, 2.0, -72], [0, 0, 0, 1]])
image = nib.Nifti1Image(np.zeros((91, 109, 91), np.uint8), affine)

tractogram = nib.streamlines.Tractogram(
    fibers,
    data_per_point={"fa": [v[:, None] for v in fa]},
    data_per_streamline={"confidence": confidence[:, None]},
    affine_to_rasmm=np.eye(4),
)
header = {nib.streamlines.Field.VOXEL_TO_RASMM: affine,
          nib.streamlines.Field.VOXEL_SIZES: (2.0, 2.0, 2.0),
          nib.streamlines.Field.DIMENSIONS: (91, 109, 91),
          nib.streamlines.Field.VOXEL_ORDER: "LAS"}
nib.streamlines.save(tractogram, os.path.join(OUT, "fibers.trk"), header=header)
nib.streamlines.save(nib.streamlines.Tractogram(fibers, affine_to_rasmm=np.eye(4)), os.path.join(OUT, "fibers.tck"))

# Big-endian .trk: swap every header field (by nibabel's own header layout) and the body.
trk = nib.streamlines.trk
raw = open(os.path.join(OUT, "fibers.trk"), "rb").read()
hdr = np.frombuffer(raw[:1000], dtype=trk.header_2_dtype)
be = hdr.astype(trk.header_2_dtype.newbyteorder(">")).tobytes()
body, at = bytearray(), 1000
ns, np_ = int(hdr["nb_scalars_per_point"][0]), int(hdr["nb_properties_per_streamline"][0])
while at < len(raw):
    n = struct.unpack("<i", raw[at:at + 4])[0]
    words = n * (3 + ns) + np_
    body += struct.pack(">i", n)
    body += struct.pack(f">{words}f", *struct.unpack(f"<{words}f", raw[at + 4:at + 4 + 4 * words]))
    at += 4 + 4 * words
open(os.path.join(OUT, "fibers_be.trk"), "wb").write(be + bytes(body))

# .tsf: MRtrix's track scalar file, the .tck's layout with one value per point.
def write_tsf(path, per_fiber):
    values = []
    for v in per_fiber:
        values += list(v) + [float("nan")]
    values.append(float("inf"))
    head = "mrtrix track scalars\ndatatype: Float32LE\ncount: %d\n" % len(per_fiber)
    offset = len(head) + len("file: . \nEND\n") + 4
    head += "file: . %d\nEND\n" % offset
    head = head.encode().ljust(offset, b"\0")
    open(path, "wb").write(head + struct.pack("<%df" % len(values), *values))
write_tsf(os.path.join(OUT, "fa.tsf"), fa)

for name, positions, offsets in [("fibers.trx", np.float32, np.uint32), ("fibers_f16.trx", np.float16, np.uint64)]:
    t = tmm.TrxFile.from_tractogram(tractogram, image, {"positions": positions, "offsets": offsets,
                                                        "dpv": {"fa": np.float32}, "dps": {"confidence": np.float32}})
    for g, members in groups.items():
        t.groups[g] = members
    tmm.save(t, os.path.join(OUT, name))
    t.close()
folder = os.path.join(OUT, "fibers_trx")
shutil.rmtree(folder, ignore_errors=True)
zipfile.ZipFile(os.path.join(OUT, "fibers.trx")).extractall(folder)

polydata = vtk.vtkPolyData()
points = vtk.vtkPoints()
points.SetData(numpy_support.numpy_to_vtk(np.concatenate(fibers), deep=True))
polydata.SetPoints(points)
lines = vtk.vtkCellArray()
k = 0
for n in counts:
    lines.InsertNextCell(n)
    for i in range(n):
        lines.InsertCellPoint(k + i)
    k += n
polydata.SetLines(lines)
scalar = numpy_support.numpy_to_vtk(np.concatenate(fa), deep=True)
scalar.SetName("fa")
polydata.GetPointData().AddArray(scalar)
cell = numpy_support.numpy_to_vtk(confidence, deep=True)
cell.SetName("confidence")
polydata.GetCellData().AddArray(cell)

def legacy(name, binary, version):
    w = vtk.vtkPolyDataWriter()
    w.SetFileName(os.path.join(OUT, name))
    w.SetInputData(polydata)
    if binary:
        w.SetFileTypeToBinary()
    else:
        w.SetFileTypeToASCII()
    if version == 42:
        w.SetFileVersion(42)
    w.Write()
legacy("fibers_ascii42.vtk", False, 42)
legacy("fibers_binary42.vtk", True, 42)
legacy("fibers_ascii51.vtk", False, 51)
legacy("fibers_binary51.vtk", True, 51)

def xml(name, mode, zlib, encoded=False):
    w = vtk.vtkXMLPolyDataWriter()
    w.SetFileName(os.path.join(OUT, name))
    w.SetInputData(polydata)
    {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary, "appended": w.SetDataModeToAppended}[mode]()
    if mode == "appended":
        w.SetEncodeAppendedData(encoded)
    if zlib:
        w.SetCompressorTypeToZLib()
    else:
        w.SetCompressorTypeToNone()
    w.Write()
xml("fibers_ascii.vtp", "ascii", False)
xml("fibers_binary.vtp", "binary", False)
xml("fibers_binary_zlib.vtp", "binary", True)
xml("fibers_appended.vtp", "appended", False)
xml("fibers_appended_base64.vtp", "appended", False, encoded=True)
xml("fibers_appended_zlib.vtp", "appended", True)

# The same lines with vertex cells beside them: the reader keeps the lines.
verts = vtk.vtkCellArray()
for i in range(3):
    verts.InsertNextCell(1)
    verts.InsertCellPoint(i)
with_verts = vtk.vtkPolyData()
with_verts.DeepCopy(polydata)
with_verts.GetCellData().Initialize()
with_verts.SetVerts(verts)
w = vtk.vtkPolyDataWriter()
w.SetFileName(os.path.join(OUT, "fibers_with_vertices.vtk"))
w.SetInputData(with_verts)
w.SetFileTypeToASCII()
w.Write()
print("wrote", sorted(os.listdir(OUT)))
