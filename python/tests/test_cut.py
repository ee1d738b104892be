"""Slabs and clip planes (slab=, clip=): the pictures of one loaded scene,
cut per picture, are the command line's with --slab and --clip; a cut
leaves no trace on the next picture; a bad cut raises the flag's sentence
in the keyword's words."""

import numpy as np
import pytest

import fiberpencil
from conftest import SIZE, cli, cli_error


def test_a_cut_picture_is_the_command_lines(tmp_path, session, stroke):
    scene = session.load(stroke)
    whole = np.asarray(session.render(scene, size=SIZE, view="left"))
    cuts = [
        (dict(slab="axial:20:6"), ["--slab", "axial:20:6"]),
        (dict(clip="sagittal:0:-"), ["--clip", "sagittal:0:-"]),
        (dict(slab="coronal:-10:12", clip=["sagittal:0:-", "axial:0:+"]),
         ["--slab", "coronal:-10:12", "--clip", "sagittal:0:-", "--clip", "axial:0:+"]),
    ]
    for keywords, flags in cuts:
        picture = np.asarray(session.render(scene, size=SIZE, view="left", **keywords))
        expected = cli(tmp_path, stroke, "--view", "left", *flags)
        assert np.array_equal(picture, expected), f"{keywords}: {np.count_nonzero(picture != expected)} values differ"
        assert not np.array_equal(picture, whole)
    again = np.asarray(session.render(scene, size=SIZE, view="left"))
    assert np.array_equal(again, whole), "without slab= and clip= the scene is whole again"


def test_bad_cuts_raise_the_flags_sentence(session, stroke):
    scene = session.load(stroke)
    for keywords, flags in [
        (dict(slab="axial:20"), ["--slab", "axial:20"]),
        (dict(clip="axial:0:up"), ["--clip", "axial:0:up"]),
        (dict(clip=["axial:10:+", "axial:0:-"]), ["--clip", "axial:10:+", "--clip", "axial:0:-"]),
    ]:
        with pytest.raises(fiberpencil.Error) as e:
            session.render(scene, size=SIZE, **keywords)
        said = str(e.value)
        assert "slab" in said or "clip" in said, said
        expected = cli_error(stroke, *flags)
        # The sentence past the flag's name, and before where to read more, is the command line's.
        core = expected.split(": ", 1)[-1].split(" (see ")[0]
        assert core in said, (said, expected)
    with pytest.raises(fiberpencil.Error, match="no part of a shown level's fibers is inside slab= and clip="):
        session.render(scene, size=SIZE, slab="axial:500:2")
