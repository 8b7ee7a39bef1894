"""One row of ``rtedit batch info``: what a clip holds and how it moves, or why it cannot be read."""

from __future__ import annotations

import numpy as np

from rtedit.errors import RteditError

COLUMNS = ("path", "sha256", "kind", "frames", "fps", "duration", "joints", "roles", "units", "height", "height_m",
           "trunk_lean", "knee_flexion", "root_speed", "root_speed_m_s", "problems", "error")
"""The table's columns, in order; angles in degrees, ``height`` in file units (``units``, as ``rtedit info``
gives it) and ``height_m`` in metres, ``root_speed`` in file units per second and ``root_speed_m_s`` in metres
per second (the metres empty when the units are unknown)."""


def error_text(path: str, error: BaseException) -> str:
    """``path:line:col: what`` for a file error (which names its place), ``path: what`` otherwise."""
    text = str(error) or type(error).__name__
    if not isinstance(error, RteditError):
        text = f"{type(error).__name__}: {text}"
    return text if text.startswith(str(path)) else f"{path}: {text}"


def motion_figures(motion) -> dict:
    """Body height, mean trunk lean and knee flexion (degrees) and the mean horizontal speed of the body's
    path (the pelvis's, :func:`~rtedit.motion.kinematics.body_path`) of a skeletal motion, in file units and
    in metres, a leading reference pose left out; a figure its roles or units cannot give is None."""
    from rtedit.edit.transfer import posture
    from rtedit.motion.checks import leading_rest_pose
    from rtedit.motion.kinematics import body_height, body_path, positions
    from rtedit.motion.units import meters_per_unit
    if motion.n_frames > 2 and leading_rest_pose(motion):
        motion = motion.frames(1, None)
    p = positions(motion)
    step = np.linalg.norm(np.diff(body_path(motion)[:, [0, 2]], axis=0), axis=-1)
    out = {"units": motion.units, "height": float(body_height(motion.skeleton, p)),
           "root_speed": float(step.mean() * motion.fps) if step.size else 0.0}
    metres = meters_per_unit(motion.units)
    out.update(height_m=None if metres is None else out["height"] * metres,
               root_speed_m_s=None if metres is None else out["root_speed"] * metres)
    try:
        out.update(posture(p, motion.skeleton))
    except RteditError:
        out.update(trunk_lean=None, knee_flexion=None)
    return out


def clip_info(path: str, joint_map: dict | None = None, sha256: str | None = None) -> dict:
    """The row of one clip (see :data:`COLUMNS`); a file that cannot be read is a row with its ``error``.

    Parameters
    ----------
    path : str
    joint_map : dict, optional
        Role -> joint name, for skeletons whose names say nothing.
    sha256 : str, optional
        The file's hash when the caller has it.
    """
    from rtedit.io.input_hash import input_sha256
    from rtedit.io.describe import describe
    from rtedit.motion.motion import Motion
    from rtedit.pipeline import load_inputs
    row = dict.fromkeys(COLUMNS)
    row["path"] = str(path)
    try:
        row["sha256"] = sha256 or input_sha256(path)
        data = load_inputs([path], joint_map)[0]
        info = describe(str(path), data)
        row.update({k: info[k] for k in ("kind", "frames", "fps", "duration")})
        row["problems"] = "; ".join(info["problems"])
        if isinstance(data, Motion):
            row["joints"] = info["joints"]
            row["roles"] = " ".join(info["roles"])
            row.update(motion_figures(data))
    except (RteditError, OSError, ValueError, MemoryError) as e:
        row = dict.fromkeys(COLUMNS, None) | {"path": str(path), "sha256": row["sha256"], "error": error_text(path, e)}
    return row
