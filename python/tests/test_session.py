"""A session that keeps the device: its pictures are the command line's
for the same flags, pixel for pixel, whatever else it drew before; what
it returns is numpy's, Jupyter's and PNG's; its keywords take what users
pass (sizes, per-level lists, in-memory volumes and uncertainty) or refuse
it naming the keyword; sessions on two threads draw at once."""

import inspect
import io
import os
import subprocess
import sys
import threading

import nibabel as nib
import numpy as np
import pytest
from PIL import Image

import fiberpencil

from conftest import BIN, ROOT, SIZE, TEMPLATE, cli

BUNDLE = ROOT / "data" / "ukf_seeds_tc.vtk"


def differing(a, b):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    return int(np.count_nonzero(np.any(a != b, axis=2)))


def test_six_pictures_of_one_scene_are_the_command_lines(tmp_path, session, stroke):
    scene = session.load(stroke, levels=3)
    assert scene.streamlines == 36763 and sum(scene.level_fibers) == 36763
    cases = [
        ({}, []),
        ({"azimuth": 90, "elevation": 20}, ["--azimuth", 90, "--elevation", 20]),
        ({"zoom": 2, "kernel": 5}, ["--zoom", 2, "--kernel", 5]),
        ({"no_ssao": True, "mode": "thesis", "no_culling": True}, ["--no-ssao", "--mode", "thesis", "--no-culling"]),
        ({"size": "200x120", "roll": 30, "taper": 0.5}, ["--roll", 30, "--taper", 0.5]),
        ({"view": "superior", "frame": ((-96.5, -132.5, -78.5), (96.5, 96.5, 114.5))}, ["--view", "superior", "--frame", "mni"]),
    ]
    for keywords, flags in cases:
        size = (200, 120) if "size" in keywords else SIZE
        picture = session.render(scene, **{"size": SIZE, **keywords})
        expected = cli(tmp_path, stroke, "--levels", 3, *flags, size=size)
        assert differing(picture, expected) == 0, keywords
        assert picture.times and picture.gpu_ms is None or picture.gpu_ms > 0
        assert picture.triangles > 0


def test_a_picture_is_numpys_jupyters_and_pngs(tmp_path, session):
    scene = session.load(BUNDLE)
    picture = session.render(scene, size=(96, 64))
    pixels = np.asarray(picture)
    assert pixels.shape == (64, 96, 4) and pixels.dtype == np.uint8 and picture.shape == (64, 96, 4)
    assert np.array_equal(np.array(picture, dtype=np.float32), pixels.astype(np.float32))
    png = picture._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(png)).convert("RGBA")), pixels)
    path = tmp_path / "bundle.png"
    picture.save(path)
    assert np.array_equal(np.asarray(Image.open(path).convert("RGBA")), pixels)
    with pytest.raises(fiberpencil.Error, match="already exists"):
        picture.save(path)
    picture.save(path, overwrite=True)
    # Each pass of the fused pencil frame is timed.
    assert [k for k in picture.times] == ["fused/geometry", "fused/neighbourhood", "fused/runs", "fused/sweep"]


def test_sizes_lists_and_thresholds_are_taken_as_given(tmp_path, session):
    scene = session.load(BUNDLE)
    assert np.asarray(session.render(scene, size="160x120")).shape == (120, 160, 4)
    # (width, height), as the command line's WIDTHxHEIGHT; the array is numpy's (height, width).
    assert np.asarray(session.render(scene, size=(160, 120))).shape == (120, 160, 4)
    cuts = [float(q) for q in np.quantile(scene.uncertainty, [0.3, 0.6])]
    three = session.load(BUNDLE, thresholds=cuts)
    assert len(three.level_fibers) == 3 and three.thresholds == pytest.approx(cuts)
    assert all(n > 0 for n in three.level_fibers)
    # A level that holds nothing is said, as the command line notes it.
    with pytest.warns(UserWarning, match="level 3 holds no tube"):
        session.load(BUNDLE, thresholds=[cuts[0], 1e9])
    colors = [(1, 0, 0), (0, 0.5, 1)]
    picture = fiberpencil.render(BUNDLE, colors=colors, disabled_levels=[1], size=(160, 120))
    expected = cli(tmp_path, BUNDLE, "--color", "1,0,0", "--color", "0,0.5,1", "--disable-level", 1, size=(160, 120))
    assert differing(picture, expected) == 0
    assert differing(picture, fiberpencil.render(BUNDLE, size=(160, 120))) > 0


def test_stats_come_back_as_a_dict(tmp_path, session):
    scene = session.load(BUNDLE)
    picture = session.render(scene, size=(160, 120), stats=True)
    stats_file = tmp_path / "stats.json"
    cli(tmp_path, BUNDLE, "--stats", stats_file, size=(160, 120))
    import json

    assert picture.stats == json.loads(stats_file.read_text())
    assert 0 < picture.stats["drawn_pixels"] <= 160 * 120
    assert session.render(scene, size=(160, 120)).stats is None


def test_every_keyword_is_in_the_signature_with_its_doc():
    render = inspect.signature(fiberpencil.Session.render)
    load = inspect.signature(fiberpencil.Session.load)
    for name in ("size", "azimuth", "kernel", "mode", "no_ssao", "taper", "slices", "lod", "stats"):
        assert name in render.parameters and name in fiberpencil.Session.render.__doc__, name
    for name in ("levels", "thresholds", "style", "colors", "disabled_levels", "volume", "affine"):
        assert name in load.parameters and name in fiberpencil.Session.load.__doc__, name
    assert render.parameters["kernel"].default == 7
    with pytest.raises(TypeError, match="'kernal'"):
        fiberpencil.render(BUNDLE, kernal=5)
    package = os.path.dirname(fiberpencil.__file__)
    assert os.path.exists(os.path.join(package, "py.typed"))
    assert os.path.exists(os.path.join(package, "_fiberpencil.pyi"))
    assert fiberpencil.__version__.count(".") == 2


def test_a_volume_in_memory_is_the_files(tmp_path, session):
    image = nib.load(TEMPLATE)
    # From above and behind, where the axial slice shows beside the fibers.
    flags = dict(slices="axial:-30,sagittal:8", azimuth=200, elevation=60, size=SIZE)
    by_path = session.render(session.load(volume=TEMPLATE), **flags)
    expected = cli(tmp_path, "--volume", TEMPLATE, "--slices", "axial:-30,sagittal:8", "--azimuth", 200, "--elevation", 60)
    assert differing(by_path, expected) == 0
    assert differing(session.render(session.load(volume=image), **flags), by_path) == 0
    data = np.asanyarray(image.dataobj).astype(np.float32)
    assert differing(session.render(session.load(volume=(data, image.affine)), **flags), by_path) == 0
    shifted = image.affine.copy()
    shifted[1, 3] += 20
    assert differing(session.render(session.load(volume=(data, shifted)), **flags), by_path) > 0
    with pytest.raises(fiberpencil.Error, match="slices need a 3-D volume"):
        session.load(volume=(np.zeros((4, 4)), np.eye(4)))


def test_volume_index_gives_the_command_lines_picture(tmp_path, session):
    """Volume 2 of a 4-D file is the command line's --volume-index 2, by
    path, nibabel image or array; volume 0 differs; an index past the last
    is refused."""
    shape = (24, 20, 16)
    i, j, k = np.meshgrid(*[np.arange(n) for n in shape], indexing="ij")
    balls = []
    for v in range(3):
        inside = (i - 10 - v) ** 2 + (j - 8 - v / 2) ** 2 + (k - 7.5) ** 2 <= (6 + v) ** 2
        balls.append(np.where(inside, 100 + 40 * v + 10 * (i if v % 2 == 0 else k), 0).astype(np.float32))
    affine = np.diag([4.0, 4.0, 4.0, 1.0])
    affine[:3, 3] = [-2.0 * (n - 1) for n in shape]
    path = tmp_path / "series.nii.gz"
    image = nib.Nifti1Image(np.stack(balls, axis=-1), affine)
    nib.save(image, str(path))
    flags = dict(frame="volume", azimuth=30, elevation=30, size=SIZE)
    by_path = session.render(session.load(BUNDLE, volume=path, volume_index=2), **flags)
    view = ["--frame", "volume", "--azimuth", 30, "--elevation", 30]
    expected = cli(tmp_path, BUNDLE, "--volume", path, "--volume-index", 2, *view)
    assert differing(by_path, expected) == 0
    assert differing(session.render(session.load(BUNDLE, volume=image, volume_index=2), **flags), by_path) == 0
    in_memory = session.load(BUNDLE, volume=(np.stack(balls, axis=-1), affine), volume_index=2)
    assert differing(session.render(in_memory, **flags), by_path) == 0
    assert differing(session.render(session.load(BUNDLE, volume=path), **flags), by_path) > 300
    with pytest.raises(fiberpencil.Error, match="holds 3 volumes, 0 to 2"):
        session.load(BUNDLE, volume=path, volume_index=3)
    with pytest.raises(fiberpencil.Error, match="volume_index=3: the volume holds 3 volumes, 0 to 2"):
        session.load(BUNDLE, volume=image, volume_index=3)

def test_uncertainty_per_point_by_key_and_streamlines_in_voxels(tmp_path, session, trk):
    streamlines = trk.streamlines
    lengths = np.array([len(s) for s in streamlines], dtype=np.float32)
    per_streamline = np.abs(lengths - np.median(lengths))
    per_point = np.repeat(per_streamline, lengths.astype(int))
    expected = session.render(session.load(streamlines, per_streamline, levels=3), size=SIZE)
    # One value per point is averaged along each streamline, as the command line does a per-point scalar.
    assert differing(session.render(session.load(streamlines, per_point, levels=3), size=SIZE), expected) == 0
    keyed = nib.streamlines.Tractogram(
        streamlines, data_per_streamline={"spread": per_streamline[:, None]}, affine_to_rasmm=np.eye(4)
    )
    assert differing(session.render(session.load(keyed, "spread", levels=3), size=SIZE), expected) == 0
    # A tractogram's one-value key is a scalar, as in a file: the first is the uncertainty.
    assert differing(session.render(session.load(keyed, levels=3), size=SIZE), expected) == 0
    # Streamlines in voxels, with the affine that places them.
    affine = np.array([[2.0, 0, 0, -90], [0, 2, 0, -126], [0, 0, 2, -72], [0, 0, 0, 1]])
    voxels = [nib.affines.apply_affine(np.linalg.inv(affine), s).astype(np.float32) for s in streamlines]
    placed = session.render(session.load(voxels, per_streamline, affine=affine, levels=3), size=SIZE)
    assert differing(placed, expected) < SIZE[0] * SIZE[1] // 100  # float32 rounding moves a few edges
    # One (N, 3) array is one streamline.
    one = session.load(np.asarray(streamlines[0]), levels=1)
    assert one.streamlines == 1 and one.points == len(streamlines[0])


def test_two_sessions_on_two_threads_draw_what_they_draw_alone():
    def draw(azimuth):
        with fiberpencil.Session() as s:
            scene = s.load(BUNDLE)
            return [np.asarray(s.render(scene, azimuth=azimuth + 10 * i, size=(128, 96))) for i in range(3)]

    alone = [draw(0), draw(45)]
    together = [None, None]
    threads = [threading.Thread(target=lambda i=i: together.__setitem__(i, draw(45 * i))) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together):
        assert all(differing(x, y) == 0 for x, y in zip(a, b))
    assert differing(alone[0][0], alone[1][0]) > 0


def test_the_fiberpencil_command_is_installed_with_the_package():
    command = os.path.join(os.path.dirname(sys.executable), "fiberpencil")
    run = subprocess.run([command, "info", str(BUNDLE)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "fibers: 98" in run.stdout
    assert subprocess.run([command, "info", "--no-such-flag"], capture_output=True).returncode == 2
