"""The Python package against the command line: every accepted kind of
streamlines gives the CLI's picture of the same file, pixel for pixel;
bad input raises fiberpencil.Error with the CLI's sentence; bench returns
the CLI's JSON report. Run by tests/python.rs (FIBERPENCIL_BIN is the
command line it compares with)."""

import os

import nibabel as nib
import numpy as np
import pytest

import fiberpencil

from conftest import BIN, ROOT, SIZE, TEMPLATE, cli, cli_error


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


def test_bad_input_raises_the_command_lines_sentence_in_keywords(stroke, trk):
    missing = ROOT / "no-such-file.trk"
    # Sentences that name no flag are the command line's, word for word.
    for call, sentence in [
        (lambda: fiberpencil.render(missing), cli_error(missing)),
        (lambda: fiberpencil.render(stroke, volume=stroke), cli_error(stroke, "--volume", stroke)),
    ]:
        with pytest.raises(fiberpencil.Error) as raised:
            call()
        assert str(raised.value) == sentence
        assert "\n" not in sentence
    # Those that name one name the keyword instead.
    assert "--levels" in cli_error(stroke, "--levels", 9)
    cases = [
        (lambda: fiberpencil.render(trk.streamlines, levels=9), "invalid value '9' for levels=: the number of levels must be 1 to 4"),
        (lambda: fiberpencil.render(stroke, kernel=4), "invalid value '4' for kernel="),
        (lambda: fiberpencil.render(stroke, taper=0.5, style="thesis"), "taper= is a style='pencil' setting"),
        (lambda: fiberpencil.render(stroke, colors=[(1, 0, 0)]), "1 colors= given for 2 levels: give one per level"),
        (lambda: fiberpencil.render(stroke, disabled_levels=[3]), "disabled_levels= 3: the levels are 1 to 2"),
        (lambda: fiberpencil.render(stroke, size=(0, 10)), "invalid value '0x10' for size=: \"0x10\": width and height must be 1 to 16384"),
        (lambda: fiberpencil.render(stroke, size=(1.5, 10)), "size= is two whole numbers (width, height)"),
        (lambda: fiberpencil.render(stroke, slices="axial:0"), "slices= and slice_window= draw a volume: give it with volume="),
    ]
    for call, sentence in cases:
        with pytest.raises(fiberpencil.Error) as raised:
            call()
        assert str(raised.value).startswith(sentence), str(raised.value)
        assert "--" not in str(raised.value), str(raised.value)
    n = len(trk.streamlines)
    points = len(trk.streamlines.get_data())
    with pytest.raises(fiberpencil.Error, match=f"uncertainty= has 3 values for {n} streamlines of {points} points"):
        fiberpencil.render(trk.streamlines, np.zeros(3))
    with pytest.raises(fiberpencil.Error, match=r"streamline 1 is an array of shape \[4, 2\], not \(N, 3\)"):
        fiberpencil.render([np.zeros((5, 3)), np.zeros((4, 2))])
    with pytest.raises(fiberpencil.Error, match="not a finite number"):
        fiberpencil.render([np.array([[0, 0, 0], [1, np.nan, 0]], dtype=np.float32)])
    with pytest.raises(fiberpencil.Error, match="not int"):
        fiberpencil.render(3)
    with pytest.raises(fiberpencil.Error, match="no such data_per_streamline or data_per_point key"):
        fiberpencil.render(trk.streamlines, "fa")
    # Keywords the command line would take but a picture cannot use are no keywords at all.
    for keyword in ("output", "stats_file", "counters", "print_plan", "help", "max_memory"):
        with pytest.raises(TypeError, match=keyword):
            fiberpencil.Session.render(None, None, **{keyword: True})
    assert repr(fiberpencil.Error("x")) == "Error('x')" and fiberpencil.Error.__module__ == "fiberpencil"
    assert fiberpencil.Error.__qualname__ == "Error"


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
