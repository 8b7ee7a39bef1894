"""Writing BVH files: LF line endings, tabs, ``%.6f``, each joint's own rotation order."""

from __future__ import annotations

import io as _io
import os

import numpy as np

from rtedit.motion.channels import channel_values
from rtedit.motion.motion import Motion
from rtedit.io.safe_write import write_text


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
        frame_time = motion.frame_time or f"{1.0 / motion.fps:.7f}"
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
