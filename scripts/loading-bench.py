#!/usr/bin/env python3
"""Loading speed, fiberpencil beside nibabel, in one run on the same files.

Writes the embedded scene (data/stroke.trk.gz, 36,763 fibers) and the
arcuate TRX in every format into a temporary folder, with nibabel,
trx-python and VTK, then loads each file 5 times with fiberpencil
(`cargo bench --bench loading`) and, for the formats it reads, with
nibabel.streamlines.load, and prints a markdown table of medians.
Run: pip install nibabel==5.5.0 trx-python==0.6 vtk==9.7.2 && python3 scripts/loading-bench.py
"""
import gzip
import json
import os
import statistics
import subprocess
import tempfile
import time

import nibabel as nib
import numpy as np
import trx.trx_file_memmap as tmm
import vtk
from vtk.util import numpy_support

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
tmp = tempfile.mkdtemp(prefix="fiberpencil-loading-")

trk = os.path.join(tmp, "stroke.trk")
open(trk, "wb").write(gzip.open(os.path.join(ROOT, "data", "stroke.trk.gz")).read())
stroke = nib.streamlines.load(trk)
tractogram = stroke.tractogram.to_world()
nib.streamlines.save(tractogram, os.path.join(tmp, "stroke.tck"))
ref = nib.Nifti1Image(np.zeros((1, 1, 1), np.uint8), np.eye(4))
t = tmm.TrxFile.from_tractogram(tractogram, ref)
tmm.save(t, os.path.join(tmp, "stroke.trx"))
t.close()

polydata = vtk.vtkPolyData()
points = vtk.vtkPoints()
points.SetData(numpy_support.numpy_to_vtk(np.concatenate(tractogram.streamlines).astype(np.float32), deep=True))
polydata.SetPoints(points)
lines = vtk.vtkCellArray()
k = 0
for s in tractogram.streamlines:
    lines.InsertNextCell(len(s))
    for i in range(len(s)):
        lines.InsertCellPoint(k + i)
    k += len(s)
polydata.SetLines(lines)
for name, binary in [("stroke_binary.vtk", True), ("stroke_ascii.vtk", False)]:
    w = vtk.vtkPolyDataWriter()
    w.SetFileName(os.path.join(tmp, name))
    w.SetInputData(polydata)
    w.SetFileTypeToBinary() if binary else w.SetFileTypeToASCII()
    w.Write()
w = vtk.vtkXMLPolyDataWriter()
w.SetFileName(os.path.join(tmp, "stroke_appended.vtp"))
w.SetInputData(polydata)
w.SetDataModeToAppended()
w.EncodeAppendedDataOff()
w.Write()

files = ["stroke.trk", "stroke.tck", "stroke.trx", "stroke_binary.vtk", "stroke_ascii.vtk", "stroke_appended.vtp"]
paths = [os.path.join(tmp, f) for f in files] + [os.path.join(ROOT, "data", "afq_arcuate.trx")]
out = subprocess.run(["cargo", "bench", "--quiet", "--bench", "loading", "--"] + paths, cwd=ROOT,
                     check=True, capture_output=True, text=True).stdout
ours = {json.loads(line)["file"]: json.loads(line) for line in out.splitlines() if line.startswith("{")}

def nibabel_seconds(path):
    times = []
    for _ in range(5):
        start = time.perf_counter()
        f = nib.streamlines.load(path)
        _ = f.streamlines.get_data()
        times.append(time.perf_counter() - start)
    return statistics.median(times)

print("| file | MB | fibers | fiberpencil MB/s | fiberpencil fibers/s | nibabel MB/s | nibabel fibers/s | fiberpencil / nibabel |")
print("|---|---|---|---|---|---|---|---|")
for path in paths:
    r = ours[path]
    mb = r["bytes"] / 1e6
    row = [os.path.basename(path), f"{mb:.1f}", f"{r['fibers']}", f"{mb / r['seconds']:.0f}", f"{r['fibers'] / r['seconds']:,.0f}"]
    if path.endswith((".trk", ".tck")):
        s = nibabel_seconds(path)
        row += [f"{mb / s:.0f}", f"{r['fibers'] / s:,.0f}", f"{s / r['seconds']:.1f}x"]
    else:
        row += ["–", "–", "–"]
    print("| " + " | ".join(row) + " |")
print(f"\n(files in {tmp})")
