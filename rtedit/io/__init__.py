"""Reading and writing motion files (numeric core).

One loader, :func:`load`, picks the reader by extension; every reader
raises a subclass of :class:`rtedit.errors.FileFormatError` that says
``path:line:col`` where it can.
"""

from __future__ import annotations

import os
from pathlib import Path

from rtedit.errors import FileFormatError

READERS = {".bvh": "bvh", ".npz": "npz", ".c3d": "c3d", ".trc": "trc"}


def load(path: str | os.PathLike):
    """Read a motion file: BVH -> :class:`~rtedit.motion.Motion`; NPZ, C3D, TRC ->
    :class:`~rtedit.motion.point_motion.PointMotion`."""
    path = os.fspath(path)
    ext = Path(path).suffix.lower()
    if ext not in READERS:
        known = ", ".join(sorted(READERS))
        raise FileFormatError(f"unknown file type {ext or '(no extension)'!r}; rtedit reads {known}", path)
    if not os.path.exists(path):
        raise FileFormatError("no such file", path)
    if ext == ".bvh":
        from rtedit.io.bvh_reader import read_bvh
        return read_bvh(path)
    from rtedit.io import point_files
    return {"npz": point_files.read_npz_points, "c3d": point_files.read_c3d,
            "trc": point_files.read_trc}[READERS[ext]](path)
