"""Motions inside NPZ files: skeletons as JSON strings, frames as float arrays.

A skeletal motion on its own is an NPZ with ``format = rtedit-motion/1``
and the arrays of :func:`pack` without a prefix; model files embed motions
the same way under prefixes.
"""

from __future__ import annotations

import json
import zipfile

import numpy as np

from rtedit.errors import FileFormatError, PointFileError
from rtedit.io.safe_write import write_atomic
from rtedit.motion.motion import Motion
from rtedit.motion.point_motion import PointMotion
from rtedit.motion.skeleton import Skeleton


def skeleton_to_json(sk: Skeleton) -> str:
    return json.dumps({"names": list(sk.names), "parents": sk.parents.tolist(), "offsets": sk.offsets.tolist(),
                       "channels": [list(c) for c in sk.channels], "end_sites": list(sk.end_sites)})


def skeleton_from_json(text: str) -> Skeleton:
    d = json.loads(text)
    return Skeleton(tuple(d["names"]), np.array(d["parents"]), np.array(d["offsets"]),
                    tuple(tuple(c) for c in d["channels"]), tuple(d["end_sites"]))


def pack(prefix: str, data) -> dict:
    """Arrays for an NPZ holding a Motion or PointMotion under ``prefix``."""
    if isinstance(data, Motion):
        return {f"{prefix}kind": np.array("skeleton"), f"{prefix}skeleton": np.array(skeleton_to_json(data.skeleton)),
                f"{prefix}rotations": data.rotations, f"{prefix}translations": data.translations,
                f"{prefix}fps": np.array(data.fps), f"{prefix}frame_time": np.array(data.frame_time or "")}
    return {f"{prefix}kind": np.array("points"), f"{prefix}positions": data.positions,
            f"{prefix}fps": np.array(data.fps), f"{prefix}names": np.array(data.names),
            f"{prefix}regions": np.array(json.dumps({k: list(v) for k, v in data.regions.items()})),
            f"{prefix}units": np.array(data.units), f"{prefix}point_kind": np.array(data.kind)}


def unpack(prefix: str, z, path: str):
    """The Motion or PointMotion stored under ``prefix``."""
    try:
        if str(z[f"{prefix}kind"]) == "skeleton":
            frame_time = str(z[f"{prefix}frame_time"]) if f"{prefix}frame_time" in z.files else ""
            return Motion(skeleton_from_json(str(z[f"{prefix}skeleton"])), z[f"{prefix}rotations"],
                          z[f"{prefix}translations"], float(z[f"{prefix}fps"]), frame_time or None)
        return PointMotion(z[f"{prefix}positions"], float(z[f"{prefix}fps"]), tuple(str(n) for n in z[f"{prefix}names"]),
                           json.loads(str(z[f"{prefix}regions"])), str(z[f"{prefix}units"]),
                           str(z[f"{prefix}point_kind"]))
    except KeyError as e:
        raise FileFormatError(f"NPZ lacks {e.args[0]!r}", path) from None
    except (ValueError, TypeError) as e:
        raise FileFormatError(f"NPZ entry under {prefix!r} is malformed: {e}", path) from None


MOTION_FORMAT = "rtedit-motion/1"


def npz_format(path: str) -> str:
    """The ``format`` an rtedit NPZ declares (files without one are point data)."""
    from rtedit.io.point_files import POINTS_FORMAT
    try:
        with np.load(path, allow_pickle=False) as z:
            return str(z["format"]) if "format" in z.files else POINTS_FORMAT
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        raise PointFileError(f"not a readable NPZ file ({e})", path) from None


def read_npz_motion(path: str) -> Motion:
    """Read a skeletal motion written by :func:`write_npz_motion`."""
    with np.load(path, allow_pickle=False) as z:
        return unpack("", z, path)


def write_npz_motion(motion: Motion, path, *, force: bool = False, inputs: tuple = ()) -> None:
    """Write a skeletal motion as NPZ with ``format = rtedit-motion/1`` (atomically)."""
    def write(tmp: str):
        with open(tmp, "wb") as f:
            np.savez(f, format=np.array(MOTION_FORMAT), **pack("", motion))
    write_atomic(path, write, force=force, inputs=inputs, suffix=".npz")
