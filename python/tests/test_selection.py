"""Selection by region (include=, exclude=, levels_from=): the streamlines
fiberpencil keeps from the embedded scene's file are those a reference
computed here with nibabel and numpy keeps, by the same rule: a sphere is
passed where a point or a segment of the polyline comes within its
radius; a mask where a point, or a point sampled along a segment at most
half the smallest voxel size apart, falls in a nonzero voxel (the
nearest: floor(index + 0.5) of the continuous index the inverse affine
gives)."""

import nibabel as nib
import numpy as np
import pytest

import fiberpencil

CENTRE, RADIUS = np.array([0.0, -20.0, 10.0]), 12.0
# Voxels of 2 x 2 x 2.5 mm, i running right to left (LAS storage).
AFFINE = np.array([[-2.0, 0, 0, 40], [0, 2.0, 0, -80], [0, 0, 2.5, -40], [0, 0, 0, 1]])
SHAPE = (40, 60, 40)


@pytest.fixture(scope="module")
def streamlines(trk):
    """Each streamline's points in RAS+ mm, as float64."""
    return [np.asarray(s, dtype=np.float64) for s in trk.streamlines]


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    """A mask: a box of voxels about the corpus callosum, x -10..10, y -30..10, z 10..25 mm."""
    data = np.zeros(SHAPE, dtype=np.uint8)
    ijk = np.stack(np.meshgrid(*map(np.arange, SHAPE), indexing="ij"), axis=-1).reshape(-1, 3)
    xyz = ijk @ AFFINE[:3, :3].T + AFFINE[:3, 3]
    inside = np.all((xyz >= [-10, -30, 10]) & (xyz <= [10, 10, 25]), axis=1)
    data[tuple(ijk[inside].T)] = 1
    path = tmp_path_factory.mktemp("masks") / "box.nii.gz"
    nib.save(nib.Nifti1Image(data, AFFINE), str(path))
    return path


def through_sphere(points, centre, radius):
    """Whether a point or a segment of the polyline is within `radius` of `centre`."""
    if len(points) == 1:
        return np.linalg.norm(points[0] - centre) <= radius
    a, d = points[:-1], np.diff(points, axis=0)
    length2 = np.sum(d * d, axis=1)
    t = np.where(length2 > 0, np.sum((centre - a) * d, axis=1) / np.where(length2 > 0, length2, 1), 0)
    closest = a + d * np.clip(t, 0, 1)[:, None]
    return bool(np.any(np.linalg.norm(closest - centre, axis=1) <= radius))


def through_mask(points, mask, affine, sampled=True):
    """Whether the streamline, its points or (`sampled`) the samples along
    its segments, falls in a nonzero voxel of `mask`."""
    inverse = np.linalg.inv(affine)
    step = 0.5 * np.min(np.linalg.norm(affine[:3, :3], axis=0))
    v = points @ inverse[:3, :3].T + inverse[:3, 3]
    samples = [v[:1]]
    if sampled and len(points) > 1:
        n = np.maximum(np.ceil(np.linalg.norm(np.diff(points, axis=0), axis=1) / step), 1).astype(int)
        segment = np.repeat(np.arange(len(n)), n)
        k = np.concatenate([np.arange(1, m + 1) for m in n]) / np.repeat(n, n)
        samples.append(v[segment] + (v[segment + 1] - v[segment]) * k[:, None])
    elif len(points) > 1:
        samples.append(v[1:])
    index = np.floor(np.concatenate(samples) + 0.5)
    inside = np.all((index >= 0) & (index < mask.shape), axis=1)
    i, j, k = index[inside].astype(int).T
    return bool(np.any(mask[i, j, k] != 0))


def indices(flags):
    return np.flatnonzero(np.asarray(flags))


def test_a_sphere_include_keeps_the_reference_streamlines(session, stroke, streamlines):
    want = indices([through_sphere(s, CENTRE, RADIUS) for s in streamlines])
    assert 0 < len(want) < len(streamlines)
    scene = session.load(stroke, include="sphere:0,-20,10,12")
    np.testing.assert_array_equal(scene._native.kept, want)
    assert scene.streamlines == len(want)
    assert scene.points == sum(len(streamlines[i]) for i in want)
    assert sum(scene.level_fibers) == len(want)


def test_a_mask_exclude_drops_the_reference_streamlines(session, stroke, streamlines, box):
    image = nib.load(str(box))
    mask = np.asanyarray(image.dataobj)
    crossing = np.array([through_mask(s, mask, image.affine) for s in streamlines])
    by_points = np.array([through_mask(s, mask, image.affine, sampled=False) for s in streamlines])
    # Segments are long beside the voxels: sampling them finds more crossings.
    assert by_points.sum() < crossing.sum() < len(streamlines)
    scene = session.load(stroke, exclude=box)
    np.testing.assert_array_equal(scene._native.kept, indices(~crossing))
    assert scene.points == sum(len(s) for s, c in zip(streamlines, crossing) if not c)
    # Both: through the sphere and not through the box.
    sphere = np.array([through_sphere(s, CENTRE, RADIUS) for s in streamlines])
    both = session.load(stroke, include=["sphere:0,-20,10,12"], exclude=[box])
    np.testing.assert_array_equal(both._native.kept, indices(sphere & ~crossing))
    inside = session.load(stroke, include=box)
    np.testing.assert_array_equal(inside._native.kept, indices(crossing))


def test_the_levels_are_from_the_kept_streamlines_unless_from_all(session, stroke):
    whole = session.load(stroke, levels=3)
    assert whole._native.kept is None
    kept = session.load(stroke, levels=3, include="sphere:0,-20,10,12")
    from_all = session.load(stroke, levels=3, include="sphere:0,-20,10,12", levels_from="all")
    np.testing.assert_array_equal(from_all.thresholds, whole.thresholds)
    np.testing.assert_array_equal(from_all.uncertainty, whole.uncertainty[from_all._native.kept])
    assert kept.thresholds != whole.thresholds
    assert sum(kept.level_fibers) == sum(from_all.level_fibers) == len(kept._native.kept)


def test_refusals_name_the_keyword(session, stroke, tmp_path):
    with pytest.raises(fiberpencil.Error, match="no streamline passes through every include= and no exclude="):
        session.load(stroke, include="sphere:500,0,0,5")
    with pytest.raises(fiberpencil.Error, match="is not sphere:X,Y,Z,R"):
        session.load(stroke, include="sphere:1,2,3")
    with pytest.raises(fiberpencil.Error, match="the mask of exclude="):
        session.load(stroke, exclude=tmp_path / "missing.nii.gz")
