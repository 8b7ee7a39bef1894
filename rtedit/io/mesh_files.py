"""Mesh files: Wavefront OBJ (vertices and polygon faces)."""

from __future__ import annotations

import os

import numpy as np

from rtedit.errors import MotionError
from rtedit.io.safe_write import write_atomic


def write_obj(path: str | os.PathLike, vertices, faces, *, comment: str = "", force: bool = False,
              inputs: tuple = ()) -> None:
    """Write a mesh as OBJ: ``v x y z`` lines, then ``f`` lines with 1-based indices.

    Parameters
    ----------
    vertices : ndarray of shape (n_vertices, 3)
    faces : ndarray of shape (n_faces, 3 or 4)
        0-based vertex indices (triangles or quads).
    comment : str
        Written as ``#`` lines at the top (units, source, licence).
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3:
        raise MotionError(f"vertices must have shape (n, 3), got {v.shape}")
    if f.ndim != 2 or f.shape[1] not in (3, 4) or (f.size and (f.min() < 0 or f.max() >= len(v))):
        raise MotionError(f"faces must have shape (n, 3) or (n, 4) with indices below {len(v)}")
    head = "".join(f"# {line}\n" for line in comment.splitlines())

    def write(tmp: str):
        with open(tmp, "w", encoding="utf-8", newline="\n") as out:
            out.write(head)
            np.savetxt(out, v, fmt="v %.6f %.6f %.6f")
            np.savetxt(out, f + 1, fmt="f" + " %d" * f.shape[1])
    write_atomic(path, write, force=force, inputs=inputs, suffix=".obj")
