"""fiberpencil from Python: DTI fiber tracts drawn in the pencil style of
Hermosilla's thesis, each fiber's uncertainty level in its own tone, on
Vulkan (headless: lavapipe where there is no GPU).

``render`` and ``bench`` run the command line's ``render`` and ``bench``
(the same code, flags and sentences): the keyword arguments become its
flags (``kernel=5`` is ``--kernel 5``, ``no_ssao=True`` is ``--no-ssao``,
a list is comma-separated), and a refusal raises ``fiberpencil.Error``
with the command line's sentence.

Streamlines may be a path (any file the command line reads), a nibabel
``ArraySequence``, ``Tractogram`` or loaded ``TractogramFile``, a dipy
``StatefulTractogram`` (in any space and origin: its points are taken
to RAS+ millimetres as they are copied), or a list of (N, 3) arrays. The
points are read in place and copied once, into the renderer's fibers.
"""

import json
import os
import tempfile

import numpy as np

from ._fiberpencil import Error
from ._fiberpencil import bench as _bench
from ._fiberpencil import render as _render
from ._fiberpencil import streamlines as _fibers

__all__ = ["Error", "render", "bench"]


def _flags(style):
    args = []
    for key, value in style.items():
        flag = "--" + key.replace("_", "-")
        if value is True:
            args.append(flag)
        elif value is False or value is None:
            continue
        elif isinstance(value, (list, tuple)):
            args += [flag, ",".join(str(v) for v in value)]
        else:
            args += [flag, os.fspath(value) if isinstance(value, os.PathLike) else str(value)]
    return args


def _sequence(seq):
    """nibabel's ArraySequence as it is: its data, offsets and lengths."""
    return {
        "points": np.ascontiguousarray(seq._data, dtype=np.float32),
        "offsets": np.ascontiguousarray(seq._offsets, dtype=np.int64),
        "lengths": np.ascontiguousarray(seq._lengths, dtype=np.int64),
    }


def _to_rasmm(sft):
    """The 4x4 that takes a dipy StatefulTractogram's points, in its space
    and origin, to RAS+ millimetres with voxel centres at integers (as
    ``to_rasmm()`` and ``to_center()`` would, without changing it)."""
    space = str(getattr(sft.space, "value", sft.space)).lower()
    origin = str(getattr(sft.origin, "value", sft.origin)).lower()
    affine = np.asarray(sft.affine, dtype=np.float64)
    sizes = np.asarray(sft.voxel_sizes, dtype=np.float64)
    corner = origin in ("corner", "trackvis")
    if space == "rasmm":
        m = np.eye(4)
        if corner:
            m[:3, 3] = -affine[:3, :3] @ np.full(3, 0.5)
        return m
    to_voxels = np.eye(4)
    if space == "voxmm":
        to_voxels[:3, :3] = np.diag(1.0 / sizes)
    elif space != "vox":
        raise Error(f"a StatefulTractogram in space {space!r} is not one fiberpencil knows")
    shift = np.eye(4)
    if corner:
        shift[:3, 3] = -0.5
    return affine @ shift @ to_voxels


def _streamlines(streamlines, uncertainty):
    """(FILE, the fibers' keyword arguments) for the native module."""
    given = {}
    if uncertainty is not None:
        given["uncertainty"] = np.ascontiguousarray(uncertainty, dtype=np.float32).reshape(-1)
    if isinstance(streamlines, (str, os.PathLike)):
        if uncertainty is not None:
            raise Error("give the uncertainty with streamlines, not with a file (its scalars are chosen by scalar=NAME)")
        return os.fspath(streamlines), {}
    if all(hasattr(streamlines, a) for a in ("space", "origin", "affine", "streamlines")):
        return None, {**given, **_sequence(streamlines.streamlines), "transform": _to_rasmm(streamlines)}
    tractogram = getattr(streamlines, "tractogram", streamlines)
    if hasattr(tractogram, "streamlines") and hasattr(tractogram, "affine_to_rasmm"):
        to_rasmm = np.asarray(tractogram.affine_to_rasmm, dtype=np.float64)
        transform = None if np.array_equal(to_rasmm, np.eye(4)) else to_rasmm
        return None, {**given, **_sequence(tractogram.streamlines), "transform": transform}
    if hasattr(streamlines, "_data") and hasattr(streamlines, "_offsets"):
        return None, {**given, **_sequence(streamlines)}
    try:
        pieces = [np.ascontiguousarray(s, dtype=np.float32) for s in streamlines]
    except (TypeError, ValueError) as e:
        raise Error(f"streamlines are a path, a nibabel or dipy tractogram, or a list of (N, 3) arrays, not {type(streamlines).__name__} ({e})") from None
    return None, {**given, "pieces": pieces}


def render(streamlines, uncertainty=None, *, levels=2, size=(1380, 900), volume=None, **style):
    """The picture ``fiberpencil render`` draws, as an (H, W, 4) uint8 array.

    ``uncertainty``: one value per streamline (none: the command line's
    choice, a scalar of the file or the QuickBundles distance); ``levels``:
    1 to 4 at the uncertainty's quantiles (None: the command line's
    default, one per TRX group, else 2); ``volume``:
    a NIfTI file whose slices are drawn behind (``slices="axial:-30"``,
    ``slice_window=(lo, hi)`` as ``"lo:hi"``); ``**style``: any other flag
    of ``fiberpencil render`` (``style="thesis"``, ``kernel=5``,
    ``azimuth=30``, ``zoom=2``, ...).
    """
    path, given = _streamlines(streamlines, uncertainty)
    args = [] if path is None else [path]
    if levels is not None:
        args += ["--levels", str(levels)]
    args += ["--size", f"{size[0]}x{size[1]}"]
    if volume is not None:
        args += ["--volume", os.fspath(volume)]
    if isinstance(style.get("slice_window"), (list, tuple)):
        style["slice_window"] = "{}:{}".format(*style["slice_window"])
    return _render(args + _flags(style), _fibers(**given) if given else None)


def bench(streamlines=None, uncertainty=None, **options):
    """``fiberpencil bench``'s report (its --json) as a dict. Without
    streamlines, the embedded scene (or ``model="thesis-synthetic"``);
    ``**options``: its flags (``levels=[1, 2]``, ``kernels=[7]``,
    ``sizes=["500x500"]``, ``frames=20``, ...)."""
    path, given = (None, {}) if streamlines is None else _streamlines(streamlines, uncertainty)
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "bench.json")
        args = ([] if path is None else [path]) + _flags(options) + ["--json", report]
        _bench(args, _fibers(**given) if given else None)
        with open(report) as f:
            return json.load(f)
