"""fiberpencil from Python: a tractogram loaded with nibabel, an
uncertainty computed in Python, the MNI template's slices behind.

    pip install ./python            # from the repository, in a virtual environment
    python docs/python-example.py   # writes docs/images/python-example.png

The picture is below the code, as this script wrote it (lavapipe).
"""

import pathlib

import nibabel as nib
import numpy as np

import fiberpencil

root = pathlib.Path(__file__).resolve().parents[1]
tractogram = nib.streamlines.load(str(root / "data" / "stroke.trk.gz"))
streamlines = tractogram.streamlines  # an ArraySequence, in RAS+ millimetres

# An uncertainty of our own: how much each streamline winds (its length
# over the distance between its ends, 1 for a straight one). Levels split
# it at its quantiles: level 1, the straightest third, is the surest.
def winding(s):
    length = np.linalg.norm(np.diff(s, axis=0), axis=1).sum()
    return length / max(np.linalg.norm(s[-1] - s[0]), 1e-3)

uncertainty = np.array([winding(s) for s in streamlines], dtype=np.float32)

out = root / "docs" / "images" / "python-example.png"
with fiberpencil.Session() as session:
    scene = session.load(
        streamlines,        # taken as they are: ArraySequence's data and offsets
        uncertainty,
        levels=3,
        volume=root / "data" / "MNI152_2009_template.nii.gz",
    )
    picture = session.render(scene, size=(1380, 900), slices="axial:-30,sagittal:8", azimuth=20, elevation=20, zoom=1.2)
    print(picture.shape, np.asarray(picture).dtype)  # (900, 1380, 4) uint8
    picture.save(out, overwrite=True)
print("wrote", out)
