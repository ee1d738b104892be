"""Many pictures: a turntable's animated PNG and GIF decode (by Pillow) to
its frames; ``fiberpencil.qc`` writes the cohort's rows and page, the
same here and on a Dask cluster of two worker processes, each keeping
one session."""

import subprocess

import distributed
import numpy as np
import pytest
from PIL import Image, ImageSequence

import fiberpencil

from conftest import BIN, ROOT, SIZE, cli

BUNDLE = ROOT / "data" / "ukf_seeds_tc.vtk"
FLAGS = ["--size", "96x72", "--radius", "1"]


def run(*args):
    done = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def frames(path):
    with Image.open(path) as image:
        return [np.asarray(frame.convert("RGBA")).copy() for frame in ImageSequence.Iterator(image)]


def test_a_turntables_apng_and_gif_are_its_frames(tmp_path):
    run("render", BUNDLE, *FLAGS, "--turntable", "5", "--frames-dir", tmp_path / "frames")
    want = [np.asarray(Image.open(tmp_path / "frames" / f"frame_{i:04}.png").convert("RGBA")) for i in range(1, 6)]
    assert not all(np.array_equal(want[0], w) for w in want[1:]), "the model did not turn"
    run("render", BUNDLE, *FLAGS, "--turntable", "5", "-o", tmp_path / "t.png")
    apng = frames(tmp_path / "t.png")
    assert len(apng) == 5 and all(np.array_equal(a, w) for a, w in zip(apng, want))
    with Image.open(tmp_path / "t.png") as image:
        assert image.is_animated and image.info.get("loop") == 0
    run("render", BUNDLE, *FLAGS, "--turntable", "5", "--fps", "10", "-o", tmp_path / "t.gif")
    gif = frames(tmp_path / "t.gif")
    assert len(gif) == 5
    for g, w in zip(gif, want):
        # Quantised to 256 colours: within a few steps a channel on average.
        error = np.abs(g[..., :3].astype(int) - w[..., :3].astype(int)).mean()
        assert error < 3.0, error
    with Image.open(tmp_path / "t.gif") as image:
        assert image.info.get("duration") == 100 and image.info.get("loop") == 0


def test_qc_here_and_on_a_dask_cluster(tmp_path):
    paths = []
    for i in range(4):
        path = tmp_path / f"sub-{i}.vtk"
        path.write_bytes(BUNDLE.read_bytes())
        paths.append(path)
    broken = tmp_path / "sub-broken.trk"
    broken.write_bytes(b"not a tractogram")
    paths.insert(2, broken)
    here = fiberpencil.qc(paths, tmp_path / "here", size=(64, 48), turntable=3)
    assert [(r["name"], r["error"] is None) for r in here] == [
        ("sub-0.vtk", True), ("sub-1.vtk", True), ("sub-broken.trk", False), ("sub-2.vtk", True), ("sub-3.vtk", True)
    ]
    assert "sub-broken.trk" in here[2]["error"] and here[0]["figures"]["fibers"] == 98
    page = (tmp_path / "here" / "index.html").read_text()
    assert page.count("<tr") == 6 and "sub-broken.trk" in page
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            there = fiberpencil.qc(paths, tmp_path / "there", size=(64, 48), turntable=3, client=client)
            made = client.run(lambda: fiberpencil._sessions_made)
    assert all(n <= 1 for n in made.values()) and sum(made.values()) >= 1, made
    assert there == here
    for row in here[:2] + here[3:]:
        for kind in ("sheet", "turntable"):
            a, b = (tmp_path / where / row[kind] for where in ("here", "there"))
            assert a.read_bytes() == b.read_bytes(), f"{row['name']}'s {kind} differs on the cluster"
    assert (tmp_path / "there" / "index.html").read_text().count("<tr") == 6
    with pytest.raises(fiberpencil.Error, match="kernel"):
        fiberpencil.qc(paths, tmp_path / "bad", kernel=9)


def test_the_marker_is_the_command_lines(tmp_path):
    with fiberpencil.Session() as session:
        scene = session.load(BUNDLE)
        marked = session.render(scene, size=SIZE, view="anterior", marker=True).pixels
        plain = session.render(scene, size=SIZE, view="anterior").pixels
    assert np.array_equal(marked, cli(tmp_path, BUNDLE, "--view", "anterior", "--marker"))
    assert np.count_nonzero(np.any(marked != plain, axis=2)) > 50
