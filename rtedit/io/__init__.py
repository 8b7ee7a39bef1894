"""Reading and writing motion files (numeric core).

:func:`load` picks the reader by extension and :func:`save`, its mirror,
the writer; every reader raises a subclass of
:class:`rtedit.errors.FileFormatError` that says ``path:line:col`` where it
can. Writers never overwrite an input and replace an existing output only
with ``force``.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import os
from pathlib import Path

from rtedit.errors import FileFormatError, OutputPathError
from rtedit.motion.motion import Motion
from rtedit.motion.point_motion import PointMotion
from rtedit.motion.units import check_units

USD = (".usd", ".usda", ".usdc")
READERS = {".bvh": "bvh", ".npz": "npz", ".c3d": "c3d", ".trc": "trc", ".csv": "openface", ".ply": "ply",
           **{ext: "usd" for ext in USD}}
WRITERS = {Motion: (".bvh", ".npz", *USD), PointMotion: (".npz", ".trc", ".c3d", ".ply", *USD)}
_UNITS = contextvars.ContextVar("rtedit_units", default=None)


@contextlib.contextmanager
def stated_units(units: str | None):
    """Within the block, :func:`load` gives every motion these units (``--units``; ``None``: as read)."""
    token = _UNITS.set(None if units is None else check_units(units))
    try:
        yield
    finally:
        _UNITS.reset(token)


def units_given() -> str | None:
    """The units :func:`stated_units` gives now, or ``None``."""
    return _UNITS.get()


def load(path: str | os.PathLike):
    """Read a motion file: BVH and rtedit-motion NPZ -> :class:`~rtedit.motion.Motion`;
    point NPZ, C3D, TRC, OpenFace CSV (68 landmarks, :mod:`rtedit.io.openface`) and PLY particle
    sequences (``name.####.ply`` or any one numbered file of it, :mod:`rtedit.io.ply_files`) ->
    :class:`~rtedit.motion.point_motion.PointMotion`; USD (``.usd``, ``.usda``, ``.usdc``): its
    first skeleton as a Motion, else its point cloud or animated mesh as a PointMotion.

    Within :func:`stated_units` every motion has the units it states (``--units``).
    """
    data = _read(path)
    units = _UNITS.get()
    if units is None or data.units == units:
        return data
    return data.replace(units=units) if isinstance(data, Motion) else dataclasses.replace(data, units=units)


def _read(path: str | os.PathLike):
    """The file read by the reader of its extension (see :func:`load`)."""
    path = os.fspath(path)
    ext = Path(path).suffix.lower()
    if ext not in READERS and os.path.isfile(path):
        from rtedit.io.openface import is_openface_csv, read_openface_csv
        if is_openface_csv(path):  # an OpenFace track under another name (.txt, none)
            return read_openface_csv(path)
    if ext not in READERS:
        known = ", ".join(sorted(READERS))
        raise FileFormatError(f"unknown file type {ext or '(no extension)'!r}; rtedit reads {known}", path)
    if ext == ".ply":  # a sequence: a pattern with '#' names no one file
        from rtedit.io.ply_files import read_ply_sequence
        return read_ply_sequence(path)
    if not os.path.exists(path):
        raise FileFormatError("no such file", path)
    if ext == ".bvh":
        from rtedit.io.bvh_reader import read_bvh
        return read_bvh(path)
    if ext == ".csv":
        from rtedit.io.openface import read_openface_csv
        return read_openface_csv(path)
    if ext in USD:
        from rtedit.io.usd_files import load_usd
        return load_usd(path)
    from rtedit.io import point_files
    if ext == ".npz":
        from rtedit.io.npz_motion import MOTION_FORMAT, npz_format, read_npz_motion
        if npz_format(path) == MOTION_FORMAT:
            return read_npz_motion(path)
    return {"npz": point_files.read_npz_points, "c3d": point_files.read_c3d,
            "trc": point_files.read_trc}[READERS[ext]](path)


def save(obj: Motion | PointMotion, path: str | os.PathLike, *, force: bool = False, inputs: tuple = ()) -> None:
    """Write a motion by the path's extension (the mirror of :func:`load`).

    A skeletal motion goes to BVH (its own frame time text kept), NPZ or USD
    (:mod:`rtedit.io.usd_files`); point data to NPZ, TRC, C3D, USD or a PLY sequence (``name.####.ply``, or
    ``name.ply`` as ``name.0001.ply`` ...: one file per frame). Files are
    written atomically.

    Parameters
    ----------
    force : bool
        Replace an existing file (never one of ``inputs``).
    inputs : tuple of path
        Files the result was made from; writing over one is refused.
    """
    ext = Path(path).suffix.lower()
    kind = Motion if isinstance(obj, Motion) else PointMotion if isinstance(obj, PointMotion) else None
    if kind is None:
        raise TypeError(f"save writes a Motion or PointMotion, not {type(obj).__name__}")
    if ext not in WRITERS[kind]:
        what = "a skeletal motion" if kind is Motion else "point data"
        raise OutputPathError(f"{path}: {what} is written as {' or '.join(WRITERS[kind])}")
    if ext in USD:
        from rtedit.io.usd_files import save_usd
        save_usd(obj, path, force=force, inputs=inputs)
    elif kind is Motion and ext == ".bvh":
        from rtedit.io.bvh_writer import write_bvh
        write_bvh(obj, path, force=force, inputs=inputs)
    elif kind is Motion:
        from rtedit.io.npz_motion import write_npz_motion
        write_npz_motion(obj, path, force=force, inputs=inputs)
    elif ext == ".npz":
        from rtedit.io.point_files import write_npz_points
        write_npz_points(obj, path, force=force, inputs=inputs)
    elif ext == ".ply":
        from rtedit.io.ply_files import write_ply_sequence
        write_ply_sequence(obj, path, force=force, inputs=inputs)
    elif ext == ".c3d":
        from rtedit.io.point_files import write_c3d
        write_c3d(obj, path, force=force, inputs=inputs)
    else:
        from rtedit.io.point_files import write_trc
        write_trc(obj, path, force=force, inputs=inputs)
