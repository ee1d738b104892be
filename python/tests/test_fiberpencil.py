"""The Python package against the command line: every accepted kind of
streamlines gives the CLI's picture of the same file, pixel for pixel;
bad input raises fiberpencil.Error with the CLI's sentence; bench returns
the CLI's JSON report. Run by tests/python.rs (FIBERPENCIL_BIN is the
command line it compares with)."""

import gzip
import os
import pathlib
import shutil
import subprocess

import nibabel as nib
import numpy as np
import pytest
from PIL import Image

import fiberpencil

ROOT = pathlib.Path(__file__).resolve().parents[2]
TEMPLATE = ROOT / "data" / "MNI152_2009_template.nii.gz"
BIN = os.environ.get("FIBERPENCIL_BIN", str(ROOT / "target" / "release" / "fiberpencil"))
SIZE = (240, 160)


def cli(tmp_path, *args):
    """The command line's picture of `render ARGS`."""
    out = tmp_path / "cli.png"
    run = subprocess.run(
        [BIN, "render", *map(str, args), "--size", f"{SIZE[0]}x{SIZE[1]}", "-o", str(out), "--overwrite"],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    return np.asarray(Image.open(out).convert("RGBA"))


def cli_error(*args):
    """The command line's sentence for `render ARGS`."""
    run = subprocess.run([BIN, "render", *map(str, args), "-o", os.devnull + ".png"], capture_output=True, text=True)
    assert run.returncode != 0
    return run.stderr.strip().removeprefix("fiberpencil: ")


@pytest.fixture(scope="module")
def stroke(tmp_path_factory):
    """The embedded scene's file, unzipped (dipy reads .trk, not .trk.gz)."""
    path = tmp_path_factory.mktemp("data") / "stroke.trk"
    with gzip.open(ROOT / "data" / "stroke.trk.gz") as src, open(path, "wb") as dst:
        shutil.copyfileobj(src, dst)
    return path


@pytest.fixture(scope="module")
def trk(stroke):
    return nib.streamlines.load(str(stroke))


def test_every_kind_of_streamlines_gives_the_command_lines_picture(tmp_path, stroke, trk):
    from dipy.io.streamline import load_tractogram

    expected = cli(tmp_path, stroke)
    assert expected.shape == (SIZE[1], SIZE[0], 4)
    sft = load_tractogram(str(stroke), "same", bbox_valid_check=False)
    in_voxels = load_tractogram(str(stroke), "same", bbox_valid_check=False)
    in_voxels.to_vox()
    in_voxels.to_corner()
    in_voxmm = load_tractogram(str(stroke), "same", bbox_valid_check=False)
    in_voxmm.to_voxmm()
    from_corner = load_tractogram(str(stroke), "same", bbox_valid_check=False)
    from_corner.to_corner()
    inputs = {
        "path": str(stroke),
        "pathlib.Path": stroke,
        "nibabel TrkFile": trk,
        "nibabel Tractogram": trk.tractogram,
        "nibabel ArraySequence": trk.streamlines,
        "list of arrays": list(trk.streamlines),
        "dipy StatefulTractogram": sft,
        "dipy, in voxels from the corner": in_voxels,
        "dipy, in voxel millimetres": in_voxmm,
        "dipy, in RAS+ mm from the corner": from_corner,
    }
    for name, streamlines in inputs.items():
        got = fiberpencil.render(streamlines, size=SIZE)
        assert got.shape == expected.shape and got.dtype == np.uint8, name
        differing = np.count_nonzero(np.any(got != expected, axis=2))
        assert differing == 0, f"{name}: {differing} pixels differ from the command line's"
    # Converted for the renderer, not changed.
    assert str(in_voxels.space).lower().endswith("vox")


def test_uncertainty_from_python_is_the_files_scalar(tmp_path, trk):
    lengths = np.array([len(s) for s in trk.streamlines], dtype=np.float32)
    uncertainty = np.abs(lengths - np.median(lengths))
    path = tmp_path / "with-uncertainty.trk"
    tractogram = nib.streamlines.Tractogram(
        trk.streamlines, data_per_streamline={"uncertainty": uncertainty[:, None]}, affine_to_rasmm=np.eye(4)
    )
    nib.streamlines.save(tractogram, str(path), header=trk.header)
    expected = cli(tmp_path, path, "--levels", 3)
    got = fiberpencil.render(trk.streamlines, uncertainty, levels=3, size=SIZE)
    assert np.array_equal(got, expected)
    other = fiberpencil.render(trk.streamlines, -uncertainty, levels=3, size=SIZE)
    assert not np.array_equal(other, expected), "the uncertainty changed nothing"


def test_style_flags_and_a_volume_behind_are_the_command_lines(tmp_path, stroke):
    flags = ["--style", "thesis", "--kernel", "5", "--azimuth", "30", "--no-ssao"]
    assert np.array_equal(
        fiberpencil.render(stroke, size=SIZE, style="thesis", kernel=5, azimuth=30, no_ssao=True),
        cli(tmp_path, stroke, *flags),
    )
    slices = ["--volume", TEMPLATE, "--slices", "axial:-30,sagittal:8", "--slice-window", "100:1000"]
    got = fiberpencil.render(
        stroke, size=SIZE, volume=TEMPLATE, slices="axial:-30,sagittal:8", slice_window=(100, 1000)
    )
    assert np.array_equal(got, cli(tmp_path, stroke, *slices))
    assert not np.array_equal(got, fiberpencil.render(stroke, size=SIZE))


def test_a_trx_files_groups_are_its_levels_as_on_the_command_line(tmp_path):
    trx = ROOT / "data" / "afq_arcuate.trx"
    assert np.array_equal(fiberpencil.render(trx, levels=None, size=SIZE), cli(tmp_path, trx))
    assert not np.array_equal(fiberpencil.render(trx, levels=1, size=SIZE), cli(tmp_path, trx))


def test_bad_input_raises_the_command_lines_sentence(stroke, trk):
    missing = ROOT / "no-such-file.trk"
    cases = [
        (lambda: fiberpencil.render(missing), cli_error(missing)),
        (lambda: fiberpencil.render(trk.streamlines, levels=9), cli_error(stroke, "--levels", 9)),
        (lambda: fiberpencil.render(stroke, kernel=4), cli_error(stroke, "--kernel", 4)),
        (lambda: fiberpencil.render(stroke, volume=stroke), cli_error(stroke, "--volume", stroke)),
    ]
    for call, sentence in cases:
        with pytest.raises(fiberpencil.Error) as raised:
            call()
        assert str(raised.value) == sentence
        assert "\n" not in sentence
    n = len(trk.streamlines)
    with pytest.raises(fiberpencil.Error, match=f"the uncertainty has 3 values for {n} streamlines"):
        fiberpencil.render(trk.streamlines, np.zeros(3))
    with pytest.raises(fiberpencil.Error, match=r"streamline 1 is an array of shape \[4, 2\], not \(N, 3\)"):
        fiberpencil.render([np.zeros((5, 3)), np.zeros((4, 2))])
    with pytest.raises(fiberpencil.Error, match="not a finite number"):
        fiberpencil.render([np.array([[0, 0, 0], [1, np.nan, 0]], dtype=np.float32)])
    with pytest.raises(fiberpencil.Error, match="not int"):
        fiberpencil.render(3)


def test_bench_returns_the_command_lines_report():
    report = fiberpencil.bench(
        ROOT / "data" / "ukf_seeds_tc.vtk", levels=[1, 2], kernels=[7], sizes=["96x64"], frames=3, warmup=1
    )
    assert report["dataset"]["fibers"] == 98
    cells = report["cells"]
    assert [(c["levels"], c["kernel"], c["width"], c["height"]) for c in cells] == [(1, 7, 96, 64), (2, 7, 96, 64)]
    assert all(c["gpu_ms"]["p5"] <= c["gpu_ms"]["median"] <= c["gpu_ms"]["p95"] for c in cells)
    # Every fiber is drawn at either level count.
    assert cells[0]["triangles"] == cells[1]["triangles"] > 0
