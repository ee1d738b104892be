"""color_by="direction": the picture is the command line's --color-by
direction, legend included, and differs from the levels' colours;
palette="mono" is grey and refuses direction colours; tubes="round" is the
command line's --tubes round."""

import numpy as np
import pytest

import fiberpencil
from conftest import SIZE, cli


def test_direction_colours_are_the_command_lines(tmp_path, session, stroke):
    scene = session.load(stroke)
    for mode in ("fused", "thesis"):
        picture = np.asarray(session.render(scene, size=SIZE, view="superior", color_by="direction", mode=mode))
        expected = cli(tmp_path, stroke, "--view", "superior", "--color-by", "direction", "--mode", mode)
        assert np.array_equal(picture, expected), f"{mode}: {np.count_nonzero(picture != expected)} values differ"
        by_level = np.asarray(session.render(scene, size=SIZE, view="superior", mode=mode))
        assert np.count_nonzero(np.any(picture != by_level, axis=-1)) > picture.shape[0] * picture.shape[1] // 10
    with pytest.raises(fiberpencil.Error, match="color_by="):
        session.render(scene, size=SIZE, color_by="hue")


def test_mono_is_grey_and_the_command_lines(tmp_path, session, stroke):
    scene = session.load(stroke, palette="mono", levels=3)
    picture = np.asarray(session.render(scene, size=SIZE, view="superior"))
    expected = cli(tmp_path, stroke, "--view", "superior", "--palette", "mono", "--levels", "3")
    assert np.array_equal(picture, expected), f"{np.count_nonzero(picture != expected)} values differ"
    assert np.array_equal(picture[..., 0], picture[..., 1]) and np.array_equal(picture[..., 1], picture[..., 2])
    with pytest.raises(fiberpencil.Error, match="greys only"):
        session.render(scene, size=SIZE, color_by="direction")


def test_round_tubes_are_the_command_lines(tmp_path, session, stroke):
    scene = session.load(stroke)
    picture = np.asarray(session.render(scene, size=SIZE, view="superior", tubes="round"))
    expected = cli(tmp_path, stroke, "--view", "superior", "--tubes", "round")
    assert np.array_equal(picture, expected), f"{np.count_nonzero(picture != expected)} values differ"
    sided = np.asarray(session.render(scene, size=SIZE, view="superior"))
    assert np.count_nonzero(np.any(picture != sided, axis=-1)) > 0
    with pytest.raises(fiberpencil.Error, match="tubes="):
        session.render(scene, size=SIZE, tubes="square")
