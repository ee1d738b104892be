"""Types of the native module (python/src/lib.rs); the package's own
modules wrap it with keywords."""

from typing import List, Optional, Sequence, Tuple

import numpy as np

__version__: str

class Error(Exception): ...

class Streamlines: ...

class Scene:
    name: str
    counts: Tuple[int, int]
    uncertainty: np.ndarray
    uncertainty_source: str
    level_fibers: List[int]
    thresholds: List[float]
    warnings: List[str]
    kept: Optional[np.ndarray]

class Session:
    device: str
    def __init__(self, device: Optional[str] = None, validation: Optional[bool] = None) -> None: ...
    def close(self) -> None: ...
    def render(
        self, scene: Scene, args: Sequence[str], stats: bool = False
    ) -> Tuple[np.ndarray, List[Tuple[str, float]], Optional[float], float, int, Optional[str]]: ...
    def qc_subject(self, args: Sequence[str], file: str, name: str, out: str) -> str: ...

def streamlines(
    points: Optional[np.ndarray] = None,
    offsets: Optional[np.ndarray] = None,
    lengths: Optional[np.ndarray] = None,
    pieces: Optional[Sequence[np.ndarray]] = None,
    transform: Optional[np.ndarray] = None,
    fiber_scalars: Sequence[Tuple[str, np.ndarray]] = (),
    point_scalars: Sequence[Tuple[str, np.ndarray]] = (),
) -> Streamlines: ...
def load(
    args: Sequence[str],
    streamlines: Optional[Streamlines] = None,
    volume_data: Optional[np.ndarray] = None,
    volume_dims: Optional[Sequence[int]] = None,
    volume_affine: Optional[np.ndarray] = None,
) -> Scene: ...
def bench(args: Sequence[str], streamlines: Optional[Streamlines] = None) -> str: ...
def qc_plan(args: Sequence[str], out: str) -> None: ...
def qc_names(files: Sequence[str]) -> List[str]: ...
def qc_page(out: str, subjects: Sequence[str]) -> str: ...
def png(rgba: np.ndarray) -> bytes: ...
def save_png(rgba: np.ndarray, path: str, overwrite: bool = False) -> None: ...
def main(argv: Sequence[str]) -> int: ...
