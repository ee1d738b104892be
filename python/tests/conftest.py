"""What the package's tests share: the command line they compare with
(FIBERPENCIL_BIN, set by tests/python.rs) and the embedded scene's file."""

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


def cli(tmp_path, *args, size=SIZE):
    """The command line's picture of `render ARGS` at `size`."""
    out = tmp_path / "cli.png"
    run = subprocess.run(
        [BIN, "render", *map(str, args), "--size", f"{size[0]}x{size[1]}", "-o", str(out), "--overwrite"],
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
def session():
    """A session for a test module's pictures."""
    with fiberpencil.Session() as s:
        yield s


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


