"""fiberpencil from Python: DTI fiber tracts drawn in the pencil style of
Hermosilla's thesis, each fiber's uncertainty level in its own tone, on
Vulkan (headless: lavapipe where there is no GPU).

A ``Session`` keeps the device and its pipelines; ``Session.load`` reads a
tractogram once into a ``Scene`` (its uncertainty, levels and volume), and
``Session.render`` draws any number of ``Picture``\\ s of it::

    with fiberpencil.Session() as session:
        scene = session.load("data/stroke.trk.gz", levels=3)
        for view in ("0", "90", "180"):
            session.render(scene, azimuth=float(view), size=(640, 480)).save(f"{view}.png")

``render`` is the one-shot convenience over a shared session, and
``bench`` runs the command line's benchmark. The keywords are the command
line's flags (``kernel=5`` is ``render --kernel 5``) with its defaults, and
the same inputs give the same picture; a refusal raises
``fiberpencil.Error`` with the command line's sentence, worded as the
keyword.

Streamlines may be a path (any file the command line reads), a nibabel
``ArraySequence``, ``Tractogram`` or loaded ``TractogramFile``, a dipy
``StatefulTractogram`` (in any space and origin: its points are taken to
RAS+ millimetres as they are copied), a list of (N, 3) arrays or one
(N, 3) array. The points are read in place and copied once, into the
renderer's fibers.
"""

from __future__ import annotations

import inspect
import json
import os
import threading
import warnings
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _fiberpencil
from ._fiberpencil import Error, __version__

__all__ = ["Error", "Session", "Scene", "Picture", "render", "bench", "qc", "__version__"]

Color = Tuple[float, float, float]
Size = Union[Tuple[int, int], str]


#: The flags a keyword's list gives once per item.
_REPEATED = ("include", "exclude", "clip")


def _flag(name: str, value: Any) -> List[str]:
    """``--name value`` for a keyword given (None and False: not given)."""
    if name in _REPEATED and isinstance(value, (list, tuple)):
        return [arg for item in value for arg in _flag(name, item)]
    flag = "--" + name.replace("_", "-")
    if value is None or value is False:
        return []
    if value is True:
        return [flag]
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        value = ",".join(str(v) for v in value)
    return [flag, str(value)]


def _size(size: Size) -> str:
    if isinstance(size, str):
        return size
    try:
        width, height = size
    except (TypeError, ValueError):
        raise Error(f"size= is (width, height) or \"WxH\", not {size!r}") from None
    if not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in (width, height)):
        raise Error(f"size= is two whole numbers (width, height), not {size!r}")
    return f"{width}x{height}"


def _sequence(seq) -> Dict[str, np.ndarray]:
    """nibabel's ArraySequence as it is: its data, offsets and lengths."""
    return {
        "points": np.ascontiguousarray(seq._data, dtype=np.float32).reshape(-1, 3),
        "offsets": np.ascontiguousarray(seq._offsets, dtype=np.int64),
        "lengths": np.ascontiguousarray(seq._lengths, dtype=np.int64),
    }


def _to_rasmm(sft) -> np.ndarray:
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


def _scalars(data, count: int, each: str) -> List[Tuple[str, np.ndarray]]:
    """A tractogram's data_per_streamline or data_per_point: the keys that
    hold one value per streamline (or point), as scalars."""
    out = []
    for name in list(getattr(data, "keys", lambda: [])()):
        values = data[name]
        values = np.asarray(getattr(values, "_data", values), dtype=np.float32)
        if values.ndim == 2 and values.shape[1] == 1:
            values = values[:, 0]
        if values.ndim == 1 and len(values) == count:
            out.append((str(name), np.ascontiguousarray(values)))
    return out


def _points(streamlines, affine) -> Tuple[Dict[str, Any], Optional[Any]]:
    """The native module's keywords for `streamlines`, and their tractogram
    (which may hold scalars), if any."""
    if all(hasattr(streamlines, a) for a in ("space", "origin", "affine", "streamlines")):
        if affine is not None:
            raise Error("affine= is for streamlines in voxels; a StatefulTractogram knows its space")
        return {**_sequence(streamlines.streamlines), "transform": _to_rasmm(streamlines)}, streamlines
    tractogram = getattr(streamlines, "tractogram", streamlines)
    if hasattr(tractogram, "streamlines") and hasattr(tractogram, "affine_to_rasmm"):
        to_rasmm = np.asarray(tractogram.affine_to_rasmm, dtype=np.float64)
        if affine is not None:
            to_rasmm = np.asarray(affine, dtype=np.float64) @ to_rasmm
        transform = None if np.array_equal(to_rasmm, np.eye(4)) else to_rasmm
        return {**_sequence(tractogram.streamlines), "transform": transform}, tractogram
    transform = None if affine is None else np.ascontiguousarray(affine, dtype=np.float64)
    if hasattr(streamlines, "_data") and hasattr(streamlines, "_offsets"):
        return {**_sequence(streamlines), "transform": transform}, None
    if isinstance(streamlines, np.ndarray) and streamlines.ndim == 2:
        return {"pieces": [np.ascontiguousarray(streamlines, dtype=np.float32)], "transform": transform}, None
    try:
        pieces = [np.ascontiguousarray(s, dtype=np.float32) for s in streamlines]
    except (TypeError, ValueError) as e:
        raise Error(
            "streamlines are a path, a nibabel or dipy tractogram, a list of (N, 3) arrays or one (N, 3) array, "
            f"not {type(streamlines).__name__} ({e})"
        ) from None
    return {"pieces": pieces, "transform": transform}, None


def _fibers(streamlines, uncertainty, affine) -> Tuple[Any, List[str]]:
    """(the native module's streamlines, the flags that pick their uncertainty)."""
    given, tractogram = _points(streamlines, affine)
    if "pieces" in given:
        lengths = np.array([len(p) for p in given["pieces"]], dtype=np.int64)
    else:
        lengths = given["lengths"]
    count, points = len(lengths), int(lengths.sum())
    per_streamline = _scalars(getattr(tractogram, "data_per_streamline", None), count, "streamline")
    per_point = _scalars(getattr(tractogram, "data_per_point", None), points, "point")
    flags: List[str] = []
    if isinstance(uncertainty, str):
        if uncertainty not in [n for n, _ in per_streamline + per_point]:
            raise Error(
                f"uncertainty={uncertainty!r}: the streamlines have no such data_per_streamline or data_per_point key "
                f"with one value each (they have {sorted(n for n, _ in per_streamline + per_point) or 'none'})"
            )
        flags = ["--scalar", uncertainty]
    elif uncertainty is not None:
        values = np.ascontiguousarray(uncertainty, dtype=np.float32).reshape(-1)
        if len(values) == count:
            per_streamline.insert(0, ("uncertainty", values))
        elif len(values) == points:
            per_point.insert(0, ("uncertainty", values))
        else:
            raise Error(
                f"uncertainty= has {len(values)} values for {count} streamlines of {points} points: "
                "give one per streamline or one per point"
            )
        flags = ["--scalar", "uncertainty"]
    native = _fiberpencil.streamlines(**given, fiber_scalars=per_streamline, point_scalars=per_point)
    return native, flags


def _volume_part(data, index: int):
    """3-D volume ``index`` of a 4-D to 7-D array or nibabel ``dataobj``
    (the axes past the third counted as one, the fourth fastest, as the
    command line's --volume-index counts them); a 3-D one as it is."""
    shape = tuple(data.shape)
    count = int(np.prod(shape[3:], dtype=np.int64))
    if not 0 <= index < count:
        held = "1 volume (0)" if count == 1 else f"{count} volumes, 0 to {count - 1}"
        raise Error(f"volume_index={index}: the volume holds {held}")
    if len(shape) <= 3:
        return data
    return data[(slice(None),) * 3 + np.unravel_index(index, shape[3:], order="F")]


def _volume(volume, volume_index: int = 0) -> Tuple[List[str], Dict[str, Any]]:
    """(the --volume and --volume-index flags, or the native module's
    volume keywords for 3-D volume ``volume_index`` of it)."""
    if volume is None:
        if volume_index:
            raise Error("volume_index= picks a volume of volume=: give it too")
        return [], {}
    if isinstance(volume, (str, os.PathLike)):
        return ["--volume", os.fspath(volume), "--volume-index", str(volume_index)], {}
    if hasattr(volume, "affine") and hasattr(volume, "dataobj"):
        # Sliced from the image's proxy: only that volume is read.
        data, affine = np.asarray(_volume_part(volume.dataobj, volume_index), dtype=np.float32), volume.affine
    elif isinstance(volume, (tuple, list)) and len(volume) == 2:
        data, affine = volume
        data = _volume_part(np.asarray(data), volume_index)
    else:
        raise Error(f"volume= is a NIfTI path, a nibabel image or (array, affine), not {type(volume).__name__}")
    data = np.asarray(data, dtype=np.float32)
    if affine is None:
        raise Error("volume= as (array, affine) needs the affine (4 x 4, voxels to RAS+ mm)")
    return [], {
        "volume_data": np.ascontiguousarray(data.reshape(-1, order="F")),
        "volume_dims": list(data.shape),
        "volume_affine": np.ascontiguousarray(affine, dtype=np.float64),
    }


class Scene:
    """A tractogram loaded once: its fibers, their uncertainty, the levels
    and the volume behind. Made by ``Session.load``."""

    def __init__(self, native):
        self._native = native

    name = property(lambda self: self._native.name, doc="Its file, or 'the streamlines'.")
    streamlines = property(lambda self: self._native.counts[0], doc="How many streamlines it holds.")
    points = property(lambda self: self._native.counts[1], doc="How many points it holds.")
    uncertainty = property(lambda self: self._native.uncertainty, doc="Each streamline's uncertainty.")
    uncertainty_source = property(lambda self: self._native.uncertainty_source, doc="Where it came from.")
    level_fibers = property(lambda self: self._native.level_fibers, doc="Streamlines per level, least uncertain first.")
    thresholds = property(lambda self: self._native.thresholds, doc="The thresholds between the levels.")
    warnings = property(lambda self: self._native.warnings, doc="What loading worked around.")
    kept = property(
        lambda self: self._native.kept,
        doc="The indices (a numpy array) of the streamlines include= and exclude= kept, or None without them.",
    )

    def __repr__(self) -> str:
        return f"<fiberpencil.Scene {self.name}: {self.streamlines} streamlines, levels {self.level_fibers}>"


class Picture:
    """One picture: ``np.asarray(picture)`` is its (H, W, 4) uint8 RGBA
    pixels; it shows itself in Jupyter and saves as PNG."""

    def __init__(self, pixels, passes, gpu_ms, wall_ms, triangles, stats):
        self.pixels: np.ndarray = pixels
        #: Each timed pass's GPU time in milliseconds, in frame order.
        self.times: Dict[str, float] = dict(passes)
        #: The frame's GPU time (None where the device has no timestamps).
        self.gpu_ms: Optional[float] = gpu_ms
        #: From submission until the frame was done.
        self.wall_ms: float = wall_ms
        self.triangles: int = triangles
        #: What the picture achieves (``render(..., stats=True)``), else None.
        self.stats: Optional[Dict[str, Any]] = None if stats is None else json.loads(stats)

    @property
    def shape(self) -> Tuple[int, int, int]:
        return self.pixels.shape

    @property
    def width(self) -> int:
        return self.pixels.shape[1]

    @property
    def height(self) -> int:
        return self.pixels.shape[0]

    def __array__(self, dtype=None, copy=None):
        if copy is False and dtype not in (None, np.uint8):
            raise ValueError("a Picture is uint8: it cannot be another dtype without a copy")
        pixels = self.pixels if dtype is None else self.pixels.astype(dtype)
        return pixels.copy() if copy else pixels

    def _repr_png_(self) -> bytes:
        return _fiberpencil.png(self.pixels)

    def save(self, path: Union[str, os.PathLike], *, overwrite: bool = False) -> None:
        """Writes the picture as a PNG file (through a temporary file renamed
        into place; an existing file only with ``overwrite``)."""
        _fiberpencil.save_png(self.pixels, os.fspath(path), overwrite)

    def __repr__(self) -> str:
        return f"<fiberpencil.Picture {self.width}x{self.height}, {self.gpu_ms} ms on the GPU>"


class Session:
    """A device and its pipelines, kept for any number of pictures.

    ``device``: a part of the device's name (default: ``FIBERPENCIL_DEVICE``,
    else the first GPU, else lavapipe); ``validation``: the Vulkan
    validation layer, whose messages raise ``Error`` (default:
    ``FIBERPENCIL_VALIDATION=1``). Use it as a context manager, or
    ``close()`` it, to give the device back. One session draws one picture
    at a time; sessions on several threads draw at once.
    """

    def __init__(self, device: Optional[str] = None, *, validation: Optional[bool] = None):
        self._native = _fiberpencil.Session(device, validation)

    @property
    def device(self) -> str:
        """The device's name."""
        return self._native.device

    def close(self) -> None:
        self._native.close()

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def load(
        self,
        streamlines=None,
        uncertainty: Union[None, str, Sequence[float], np.ndarray] = None,
        *,
        affine: Optional[np.ndarray] = None,
        levels: Optional[int] = None,
        thresholds: Optional[Sequence[float]] = None,
        style: str = "pencil",
        radius: Optional[float] = None,
        palette: Optional[str] = None,
        colors: Optional[Sequence[Color]] = None,
        disabled_levels: Sequence[int] = (),
        texture_density: Optional[float] = None,
        seed: int = 1,
        tsf: Union[None, str, os.PathLike] = None,
        model: Optional[str] = None,
        volume=None,
        volume_index: int = 0,
        include=(),
        exclude=(),
        levels_from: str = "kept",
    ) -> Scene:
        """Loads a scene once, for any number of pictures.

        ``streamlines``: a path, a nibabel or dipy tractogram, a list of
        (N, 3) arrays or one (N, 3) array; none: the embedded scene (or
        ``model="synthetic:N[xP]"``). ``affine``: 4x4 that takes the
        points (in voxels, say) to RAS+ millimetres.
        ``uncertainty``: one value per streamline, one per point (averaged
        along each streamline), or the name of a ``data_per_streamline`` /
        ``data_per_point`` key (of a file: its scalar's name); none: a
        scalar whose name says uncertainty, then the first, then the
        QuickBundles distance. ``levels``: 1 to 4 at the uncertainty's
        quantiles (none: one per TRX group, else 2), or ``thresholds``
        between them. ``style``: ``"pencil"`` or ``"thesis"`` (it sets the
        tubes' radius, textures and palette, and which keywords
        ``render`` takes). ``palette``: ``"distinct"``, ``"okabe-ito"``,
        ``"thesis"`` or ``"mono"`` (greys only, for print); ``colors``: one (r, g, b) in 0..1 per level;
        ``disabled_levels``: levels (from 1) not drawn. ``radius``: the
        tubes' in mm. ``texture_density``: the share of the random
        texture's columns that hold dots; ``seed``: its seed. ``tsf``:
        MRtrix per-point scalars for a .tck. ``volume``: a NIfTI path, a
        nibabel image or ``(array, affine)``, whose slices ``render`` can
        draw behind the fibers. ``volume_index``: which 3-D volume of a
        4-D (to 7-D) ``volume`` they show (the axes past the third counted
        as one, the fourth fastest, as ``--volume-index`` counts them): of
        a path or a nibabel image only that volume is read, of an array it
        is taken along those axes. ``include``, ``exclude``: a region or a
        list of them, each a NIfTI mask's path (its nonzero voxels, placed
        by its affine) or ``"sphere:X,Y,Z,R"`` (RAS+ mm): only the
        streamlines that pass through every include and no exclude are
        kept. ``levels_from``: ``"kept"`` (the levels and thresholds of the
        kept streamlines) or ``"all"`` (those of all of them, applied to the
        kept ones).
        """
        args: List[str] = []
        native = None
        if streamlines is None:
            pass
        elif isinstance(streamlines, (str, os.PathLike)):
            if uncertainty is not None and not isinstance(uncertainty, str):
                raise Error("uncertainty= of a file is the name of its scalar; values go with streamlines, not a path")
            if affine is not None:
                raise Error("affine= is for streamlines given as arrays; a file's points are placed by its header")
            args.append(os.fspath(streamlines))
            args += _flag("scalar", uncertainty)
        else:
            native, picked = _fibers(streamlines, uncertainty, affine)
            args += picked
        if streamlines is None and (uncertainty is not None or affine is not None):
            raise Error("uncertainty= and affine= go with streamlines: give them too")
        if levels is not None and thresholds is not None:
            raise Error("give levels= or thresholds= (which sets the number of levels), not both")
        args += _flag("levels", levels) + _flag("thresholds", thresholds) + _flag("style", style)
        args += _flag("radius", radius) + _flag("palette", palette) + _flag("texture_density", texture_density)
        args += _flag("seed", seed) + _flag("tsf", tsf) + _flag("model", model)
        for color in colors or ():
            args += _flag("color", color)
        for level in disabled_levels:
            args += _flag("disable_level", level)
        args += _flag("include", include) + _flag("exclude", exclude)
        args += _flag("levels_from", levels_from)
        volume_flags, volume_data = _volume(volume, volume_index)
        scene = Scene(_fiberpencil.load(args + volume_flags, native, **volume_data))
        for warning in scene.warnings:
            warnings.warn(warning, stacklevel=2)
        return scene

    def render(
        self,
        scene: Scene,
        *,
        size: Size = (1380, 900),
        view: Optional[str] = None,
        azimuth: float = 0.0,
        elevation: float = 0.0,
        roll: float = 0.0,
        up: Optional[Sequence[float]] = None,
        projection: str = "perspective",
        zoom: float = 1.0,
        frame: Union[str, Tuple[Sequence[float], Sequence[float]]] = "model",
        kernel: int = 7,
        mode: Optional[str] = None,
        color_by: str = "level",
        tubes: str = "sided",
        no_culling: bool = False,
        post: str = "fragment",
        gbuffer: str = "rgba32f",
        no_ssao: bool = False,
        ssao_scope: str = "level",
        background: Color = (1.0, 1.0, 1.0),
        outline_size: int = 1,
        direction: Optional[str] = None,
        signs: Optional[str] = None,
        surface_diameters: Optional[float] = None,
        outline_diameters: Optional[float] = None,
        dot_pixels: Optional[float] = None,
        stroke_pixels: Optional[float] = None,
        wash: Optional[float] = None,
        taper: Optional[float] = None,
        tube_pixels: Optional[float] = None,
        strokes: Optional[str] = None,
        depth_threshold: Optional[float] = None,
        outline_depth_threshold: Optional[float] = None,
        ssao_depth_threshold: Optional[float] = None,
        ssao_min_distance: Optional[float] = None,
        ssao_max_distance: Optional[float] = None,
        slices: Optional[str] = None,
        slice_window: Optional[Tuple[float, float]] = None,
        slice_colormap: str = "grey",
        slice_opacity: float = 1.0,
        lod: Optional[float] = None,
        slab: Optional[str] = None,
        clip: Union[str, Sequence[str]] = (),
        allow_empty: bool = False,
        marker: bool = False,
        stats: bool = False,
    ) -> Picture:
        """Draws ``scene``, as ``fiberpencil render`` with the same flags would.

        The view: ``size`` as (width, height) or ``"WxH"`` (the picture's
        array is (height, width, 4)); ``view``, one of ``"left"``,
        ``"right"``, ``"superior"``, ``"inferior"``, ``"anterior"``,
        ``"posterior"`` (RAS+), or ``azimuth`` (degrees about the superior
        axis, 0 looks from the right) and ``elevation``; ``up``, a world
        direction (x, y, z) to point up on screen; ``roll`` (degrees about
        the viewing axis, after ``up``); ``projection`` ``"perspective"``
        or ``"parallel"``; ``zoom`` (1 fits the frame); ``frame``, what
        zoom 1 fits: ``"model"``, ``"volume"``, ``"mni"`` (the MNI152
        template's bounds, the same for every subject) or a box
        ``((x0, y0, z0), (x1, y1, z1))`` in millimetres.
        The passes: ``kernel`` 7 or 5; ``mode`` ``"fused"`` or
        ``"thesis"`` (default: the style's); ``color_by`` ``"level"`` or
        ``"direction"`` (each pixel its fiber's direction as RGB, red
        left-right, green anterior-posterior, blue superior-inferior, with
        the orientation marker in those colours as the legend); ``tubes``
        ``"sided"`` (the thesis's 4-sided tubes) or ``"round"`` (a quad a
        segment, each pixel on the segment's capsule); ``no_culling``: draw
        every tube (without it, the tubes hidden behind nearer ones are
        left out; the picture is the same); ``post`` ``"fragment"`` or
        ``"compute"``; ``gbuffer`` ``"rgba32f"`` or ``"rgba16f"``;
        ``no_ssao``; ``ssao_scope`` ``"level"`` or ``"global"``;
        ``background`` (r, g, b); ``outline_size`` in pixels;
        ``direction`` ``"ndc"`` or ``"pixels"``; ``signs`` ``"summed"`` or
        ``"aligned"``. The pencil style's scales: ``surface_diameters``,
        ``outline_diameters``, ``dot_pixels``, ``stroke_pixels``, ``wash``,
        ``taper``, ``tube_pixels``; the thesis's: ``strokes``,
        ``depth_threshold``, ``outline_depth_threshold``,
        ``ssao_depth_threshold``, ``ssao_min_distance``,
        ``ssao_max_distance`` (``fiberpencil render --help`` says what
        each does and its default). The scene's volume: ``slices``
        (``"axial:-30,sagittal:8"``; default: all three through its
        centre), ``slice_window`` (low, high), ``slice_colormap``,
        ``slice_opacity``. ``lod``: drop the points that move a fiber by
        less than this many pixels. ``slab``: ``"PLANE:MM:THICKNESS"``
        (``"axial:-30:6"``), draw only the parts of the fibers within half
        the thickness of the plane, over its slice where the scene has a
        volume and ``slices`` is not given; ``clip``: ``"PLANE:MM:+"`` or
        ``"PLANE:MM:-"`` (``"sagittal:0:-"``: the left hemisphere), or a
        list of up to three, each keeping one side. ``allow_empty``: return a blank
        picture instead of raising. ``marker``: draw the orientation marker
        (R, A, S) in the bottom-left corner. ``stats``: measure what the picture
        achieves into ``Picture.stats``.
        """
        if not isinstance(scene, Scene):
            raise Error(f"render() draws a Scene from Session.load, not {type(scene).__name__}")
        if slice_window is not None:
            slice_window = "{}:{}".format(*slice_window)
        if not isinstance(frame, str):
            try:
                (x0, y0, z0), (x1, y1, z1) = frame
            except (TypeError, ValueError):
                raise Error(f"frame= is model, volume, mni or ((x0, y0, z0), (x1, y1, z1)), not {frame!r}") from None
            frame = f"box:{x0},{y0},{z0},{x1},{y1},{z1}"
        if view is not None and (azimuth != 0.0 or elevation != 0.0):
            raise Error("give view= or azimuth= and elevation=, not both")
        given = dict(
            view=view, frame=frame, roll=roll, up=up, projection=projection, zoom=zoom, kernel=kernel, mode=mode,
            color_by=color_by, tubes=tubes, no_culling=no_culling, post=post,
            gbuffer=gbuffer, no_ssao=no_ssao, ssao=ssao_scope, background=background, outline_size=outline_size,
            direction=direction, signs=signs, surface_diameters=surface_diameters,
            outline_diameters=outline_diameters, dot_pixels=dot_pixels, stroke_pixels=stroke_pixels, wash=wash,
            taper=taper, tube_pixels=tube_pixels, strokes=strokes, depth_threshold=depth_threshold,
            outline_depth_threshold=outline_depth_threshold, ssao_depth_threshold=ssao_depth_threshold,
            ssao_min_distance=ssao_min_distance, ssao_max_distance=ssao_max_distance, slices=slices,
            slice_window=slice_window, slice_colormap=slice_colormap, slice_opacity=slice_opacity, lod=lod,
            slab=slab, clip=clip, allow_empty=allow_empty, marker=marker,
        )
        args = ["--size", _size(size)]
        if view is None:
            args += ["--azimuth", str(azimuth), "--elevation", str(elevation)]
        for name, value in given.items():
            args += _flag(name, value)
        return Picture(*self._native.render(scene._native, args, stats))


_LOAD = set(inspect.signature(Session.load).parameters) - {"self", "streamlines", "uncertainty"}
_shared: Optional[Session] = None
_shared_lock = threading.Lock()
#: How many shared sessions this process made (one at most: a Dask worker's).
_sessions_made = 0


def _session() -> Session:
    global _shared, _sessions_made
    with _shared_lock:
        if _shared is None:
            _shared = Session()
            _sessions_made += 1
        return _shared


def render(streamlines=None, uncertainty=None, **keywords) -> np.ndarray:
    """The picture ``fiberpencil render`` draws, as an (H, W, 4) uint8 array:
    ``Session.load(streamlines, uncertainty, ...)`` then
    ``Session.render(scene, ...)`` on a session shared by these calls. The
    keywords are theirs (``levels=3``, ``style="thesis"``, ``kernel=5``,
    ``size=(640, 480)``, ``volume=...``, ``slices="axial:-30"``)."""
    load = {k: keywords.pop(k) for k in list(keywords) if k in _LOAD}
    session = _session()
    scene = session.load(streamlines, uncertainty, **load)
    return session.render(scene, **keywords).pixels


def bench(streamlines=None, uncertainty=None, **options) -> Dict[str, Any]:
    """``fiberpencil bench``'s report (its ``--json``) as a dict. Without
    streamlines, the embedded scene (or ``model="thesis-synthetic"``);
    ``**options``: its flags (``levels=[1, 2]``, ``kernels=[7]``,
    ``sizes=["500x500"]``, ``frames=20``, ``warmup=1``, ...)."""
    args: List[str] = []
    native = None
    if isinstance(streamlines, (str, os.PathLike)):
        args.append(os.fspath(streamlines))
    elif streamlines is not None:
        native, picked = _fibers(streamlines, uncertainty, None)
        args += picked
    for name, value in options.items():
        args += _flag(name, value)
    return json.loads(_fiberpencil.bench(args, native))


def _qc_subject(args: List[str], file: str, name: str, out: str) -> str:
    """One subject of ``qc``, on this process's shared session (a Dask
    worker's: made once, on its first subject)."""
    return _session()._native.qc_subject(args, file, name, out)


def qc(
    files: Sequence[Union[str, os.PathLike]],
    out: Union[str, os.PathLike],
    *,
    client: Any = None,
    views: Sequence[str] = ("left", "superior", "anterior"),
    turntable: Optional[int] = 36,
    degrees: float = 360.0,
    size: Size = (320, 240),
    **options: Any,
) -> List[Dict[str, Any]]:
    """``fiberpencil qc FILES --out OUT``: per subject (a tractogram file)
    its contact sheet of ``views``, a GIF turntable of ``turntable`` frames
    over ``degrees`` (None: none) and its figures (JSON) in ``out``, then
    ``out/index.html`` for the cohort, flagging subjects far from the
    template or from the cohort. Outputs newer than their subject's file
    are kept. A subject that fails is a row with its sentence.

    ``client``: a Dask ``distributed.Client``; each subject is then a task
    on its workers, each worker process keeping one session for all its
    subjects (the files and ``out`` must be where the workers see them),
    e.g. ``Client(dask_jobqueue.SLURMCluster(...))``. None: here, one
    after another. ``size``: each tile's and frame's. ``**options``: the
    command line's flags (``levels=3``, ``frame="mni"``,
    ``style="thesis"``, ``scalar="FA"``, ...).

    Returns the rows, in the order of ``files``: ``name``, ``file``,
    ``error``, ``figures`` (fibers, points, bounds, levels, uncertainty,
    histogram, template_distance_mm), ``sheet`` and ``turntable``.
    """
    if isinstance(files, (str, os.PathLike)):
        raise Error("files= is a list of paths; for one subject give [path]")
    paths = [os.path.abspath(os.fspath(f)) for f in files]
    if not paths:
        raise Error("qc() needs the subjects' files")
    out = os.path.abspath(os.fspath(out))
    args = ["--size", _size(size), "--views", ",".join(views)]
    if turntable is None:
        args.append("--no-turntable")
    else:
        args += ["--turntable", f"{turntable}:{degrees}"]
    for name, value in options.items():
        args += _flag(name, value)
    # The plan is checked here once, so that a bad keyword is an error, not a row per subject.
    _fiberpencil.qc_plan(args, out)
    names = _fiberpencil.qc_names(paths)
    if client is None:
        rows = [_qc_subject(args, f, name, out) for f, name in zip(paths, names)]
    else:
        n = len(paths)
        futures = client.map(_qc_subject, [args] * n, paths, names, [out] * n, pure=False)
        rows = client.gather(futures)
    _fiberpencil.qc_page(out, rows)
    return [json.loads(r) for r in rows]
