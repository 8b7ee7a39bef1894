"""Writing BVH files: LF line endings, tabs, ``%.6f``, each joint's own rotation order."""

from __future__ import annotations

import io as _io
import os

import numpy as np

from rtedit.motion import quaternion as quat
from rtedit.motion.motion import Motion
from rtedit.io.safe_write import write_text


def channel_values(motion: Motion) -> np.ndarray:
    """The motion as BVH channel values, Euler angles continuous in time.

    Returns
    -------
    ndarray of shape (n_frames, n_channels)
        Degrees for rotation channels, file units for position channels, in
        the order of the skeleton's channels.
    """
    sk = motion.skeleton
    out = np.empty((motion.n_frames, sk.n_channels))
    col = 0
    by_order: dict[str, list[int]] = {}
    for j in range(sk.n_joints):
        order = sk.rotation_order(j)
        if len(order) == 3:
            by_order.setdefault(order, []).append(j)
    euler = {}
    for order, joints in by_order.items():
        angles = quat.to_euler_continuous(motion.rotations[:, joints], order)
        for k, j in enumerate(joints):
            euler[j] = angles[:, k]
    for j, chans in enumerate(sk.channels):
        order = sk.rotation_order(j)
        if 0 < len(order) < 3:
            # Fewer than three rotation channels: the joint turns about those axes only.
            full = quat.to_euler_continuous(motion.rotations[:, [j]], order + "".join(
                a for a in "XYZ" if a not in order)[: 3 - len(order)])[:, 0]
            euler[j] = full
        r = 0
        for c in chans:
            if c.endswith("position"):
                out[:, col] = motion.translations[:, j, "XYZ".index(c[0])]
            else:
                out[:, col] = euler[j][:, r]
                r += 1
            col += 1
    return out


def format_bvh(motion: Motion, frame_time: str | float | None = None) -> str:
    """BVH text for ``motion``.

    Parameters
    ----------
    frame_time : str or float, optional
        Written as given when a string (keep a file's own text, e.g.
        ``".0083333"``); default ``1 / fps`` with seven decimals.
    """
    sk = motion.skeleton
    buf = _io.StringIO()
    buf.write("HIERARCHY\n")
    children = [[] for _ in range(sk.n_joints)]
    for j in range(1, sk.n_joints):
        children[sk.parents[j]].append(j)

    def emit(j: int, depth: int):
        tab = "\t" * depth
        if sk.end_sites[j]:
            buf.write(f"{tab}End Site\n")
        else:
            buf.write(f"{tab}{'ROOT' if j == 0 else 'JOINT'} {sk.names[j]}\n")
        buf.write(f"{tab}{{\n")
        off = sk.offsets[j]
        buf.write(f"{tab}\tOFFSET {off[0]:.6f} {off[1]:.6f} {off[2]:.6f}\n")
        if not sk.end_sites[j]:
            chans = " ".join(sk.channels[j])
            buf.write(f"{tab}\tCHANNELS {len(sk.channels[j])}{' ' + chans if chans else ''}\n")
        for c in children[j]:
            emit(c, depth + 1)
        buf.write(f"{tab}}}\n")

    emit(0, 0)
    if frame_time is None:
        frame_time = f"{1.0 / motion.fps:.7f}"
    elif not isinstance(frame_time, str):
        frame_time = f"{float(frame_time):.7f}"
    buf.write(f"MOTION\nFrames: {motion.n_frames}\nFrame Time: {frame_time}\n")
    values = channel_values(motion)
    values[np.abs(values) < 5e-7] = 0.0  # no "-0.000000"
    if values.shape[1]:
        np.savetxt(buf, values, fmt="%.6f", delimiter=" ", newline="\n")
    else:
        buf.write("\n" * motion.n_frames)
    return buf.getvalue()


def write_bvh(motion: Motion, path: str | os.PathLike, *, frame_time: str | float | None = None,
              force: bool = False, inputs: tuple = ()) -> None:
    """Write ``motion`` as a BVH file (atomically; see :func:`rtedit.io.safe_write.write_text`)."""
    write_text(path, format_bvh(motion, frame_time), force=force, inputs=inputs)
