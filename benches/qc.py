#!/usr/bin/env python3
"""Cohort QC three ways (docs/BENCHMARKS.md, "A cohort's QC"): SUBJECTS
subjects (copies of data/ukf_seeds_tc.vtk, 98 streamlines, 30,662
points), each a sheet of 3 views and a 36-frame GIF turntable at 320x240,
through

- `fiberpencil qc FILES --out DIR` (one process, one session),
- `fiberpencil.qc(files, out, client=Client(LocalCluster(2 workers)))`
  (one session per worker process),
- a loop of one-shot command lines, two a subject: `render --views
  left,superior,anterior` and `render --turntable 36` (a device, its
  pipelines and the load each).

The goal: qc's cost a subject within 1.3x of what its pictures, load and
uncertainty take (qc prints those, summed over the subjects).

    target/python/bin/python benches/qc.py [FIBERPENCIL] [SUBJECTS]

FIBERPENCIL defaults to target/release/fiberpencil, SUBJECTS to 20.
"""

import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time

import distributed

import fiberpencil

ROOT = pathlib.Path(__file__).resolve().parents[1]
BIN = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "fiberpencil")
SUBJECTS = int(sys.argv[2]) if len(sys.argv) > 2 else 20
SIZE = "320x240"


def timed(f):
    started = time.perf_counter()
    f()
    return time.perf_counter() - started


def cli_qc(files, out):
    args = [BIN, "qc", *map(str, files), "--out", str(out), "--size", SIZE]
    done = subprocess.run(args, check=True, capture_output=True, text=True)
    # "... loads L s, N pictures P s, the rest (encoding, writing) R s"
    m = re.search(r"loads ([\d.]+) s, (\d+) pictures ([\d.]+) s, the rest \(encoding, writing\) ([\d.]+) s", done.stdout)
    return float(m[1]), int(m[2]), float(m[3]), float(m[4])


def one_shots(files, out):
    out.mkdir()
    for f in files:
        for flags in (["--views", "left,superior,anterior", "-o", out / f"{f.name}.sheet.png"],
                      ["--view", "left", "--turntable", "36", "-o", out / f"{f.name}.gif"]):
            subprocess.run([BIN, "render", str(f), "--size", SIZE, *map(str, flags)], check=True, capture_output=True)


def main():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        files = []
        for i in range(SUBJECTS):
            files.append(tmp / f"sub-{i:02}.vtk")
            shutil.copy(ROOT / "data" / "ukf_seeds_tc.vtk", files[-1])
        parts = []
        qc_s = timed(lambda: parts.append(cli_qc(files, tmp / "qc")))
        load, pictures, drawing, rest = parts[0]
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
            with distributed.Client(c) as client:
                client.run(lambda: None)
                dask_s = timed(lambda: fiberpencil.qc(files, tmp / "dask", size=SIZE, client=client))
        loop_s = timed(lambda: one_shots(files, tmp / "loop"))
    n = SUBJECTS
    print(f"{n} subjects, {pictures // n} pictures each at {SIZE} ({BIN})\n")
    print("| way | wall s | s a subject | ratio to load + pictures |")
    print("|---|---|---|---|")
    base = (load + drawing) / n
    for name, s in [("fiberpencil qc", qc_s), ("fiberpencil.qc, LocalCluster of 2 workers", dask_s),
                    ("one-shot render loop (2 a subject)", loop_s)]:
        print(f"| {name} | {s:.1f} | {s / n:.2f} | {s / n / base:.2f} |")
    print(f"\nqc's parts a subject: load and uncertainty {load / n:.3f} s, {pictures // n} pictures "
          f"{drawing / n:.3f} s ({1e3 * drawing / pictures:.1f} ms each), encoding and writing {rest / n:.3f} s")


if __name__ == "__main__":
    main()
