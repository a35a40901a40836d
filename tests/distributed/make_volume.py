"""Writes the distributed tests' volumes into a folder: a 61 x 53 x 67 uint16 field (sizes that 2, 3
and 4 ranks do not divide) with soft blobs, a hollow shell and a thin dense plate, as a headerless
raw file and as a gzip NRRD (also with its axes rotated 25 degrees about (1, 2, 3) in world space); as
a raw MetaImage stored with its axes permuted and one flipped, and as a detached raw NRRD whose data
follows a prefix of unknown length (byte skip -1), both read by slices (readVolumePart); and the raw
file cut short (the last rank's slices missing)."""
import gzip
import sys
from pathlib import Path

import numpy as np

out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
nx, ny, nz = 61, 53, 67
z, y, x = np.meshgrid(np.linspace(-1, 1, nz), np.linspace(-1, 1, ny), np.linspace(-1, 1, nx),
                      indexing="ij")
f = np.zeros((nz, ny, nx))
for cx, cy, cz, r in [(0.3, -0.2, 0.1, 0.35), (-0.4, 0.3, -0.3, 0.3), (0.0, 0.4, 0.5, 0.25)]:
    f += np.exp(-((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) / r ** 2)
shell = np.abs(np.sqrt(x ** 2 + y ** 2 + z ** 2) - 0.75) < 0.06
f = np.where(shell, 1.6, f)
f = np.where((np.abs(z + 0.05) < 0.04) & (np.abs(x) < 0.5), 2.0, f)  # a thin plate casting shadows
v = np.round(f / f.max() * 60000).astype("<u2")
v.tofile(out / "field.raw")
(out / "field_cut.raw").write_bytes(v.tobytes()[: v.nbytes - 10 * nx * ny * 2])
header = (f"NRRD0004\ntype: uint16\ndimension: 3\nsizes: {nx} {ny} {nz}\n"
          "spacings: 1 0.8 1.3\nendian: little\nencoding: gzip\n\n")
(out / "field.nrrd").write_bytes(header.encode() + gzip.compress(v.tobytes()))

# The same voxels placed obliquely: the index axes rotated 25 degrees about (1, 2, 3) (Rodrigues).
axis = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
a = np.radians(25.0)
k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
rot = np.eye(3) + np.sin(a) * k + (1 - np.cos(a)) * k @ k
dirs = " ".join("(%r,%r,%r)" % tuple(rot[:, i] * s) for i, s in enumerate((1.0, 0.8, 1.3)))
header = (f"NRRD0004\ntype: uint16\ndimension: 3\nsizes: {nx} {ny} {nz}\n"
          f"space: left-posterior-superior\nspace directions: {dirs}\n"
          "space origin: (0,0,0)\nendian: little\nencoding: gzip\n\n")
(out / "field_oblique.nrrd").write_bytes(header.encode() + gzip.compress(v.tobytes()))

# MetaImage, raw, attached: file axis 0 runs along world y, axis 1 along -x, axis 2 along z.
stored = np.ascontiguousarray(v[:, :, ::-1].transpose(0, 2, 1))  # [z, x reversed, y]
header = (f"ObjectType = Image\nNDims = 3\nDimSize = {ny} {nx} {nz}\n"
          "TransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = 0 0 0\n"
          "ElementSpacing = 0.8 1 1.3\nElementType = MET_USHORT\nElementDataFile = LOCAL\n")
(out / "field_flip.mha").write_bytes(header.encode() + stored.tobytes())
# NRRD, detached raw data after a prefix that only "byte skip: -1" finds.
(out / "field_skip.raw").write_bytes(b"a prefix of some length\n" * 3 + v.tobytes())
(out / "field_skip.nhdr").write_text(
    f"NRRD0004\ntype: uint16\ndimension: 3\nsizes: {nx} {ny} {nz}\nspacings: 1 0.8 1.3\n"
    "endian: little\nencoding: raw\nbyte skip: -1\ndata file: field_skip.raw\n")
