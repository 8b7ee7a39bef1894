"""From an edited feature matrix to the motion a user exports."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rtedit.decompose.particles import ParticleData
from rtedit.edit.particles import particle_clip
from rtedit.edit.postprocess import PostOptions, finish, to_file_frame
from rtedit.motion import representations
from rtedit.motion.kinematics import positions

def clip_result(model, x: np.ndarray, clip: int, post: PostOptions):
    """The edited rows of one joined clip as a Motion (file frame) or PointMotion.

    Parameters
    ----------
    x : ndarray of shape (n_frames, n_dims)
        The edited feature matrix of the whole model.
    """
    fd = model.data_
    start, stop = fd.frame_ranges[clip]
    rows = x[start:stop]
    if isinstance(fd, ParticleData):
        return particle_clip(fd, rows, clip)  # kept out of the ground (rtedit.edit.particles)
    if fd.representation == "markers":
        ref = fd.reference
        return replace(ref, positions=rows.reshape(rows.shape[0], -1, 3))
    if fd.representation == "raw":
        return rows
    prepared = fd.clips[clip]
    reference = prepared.motion
    if fd.representation == "points":
        points = representations.Points().global_positions(rows, reference)
    else:
        points = positions(representations.get(fd.representation).decode(rows, reference))
    return to_file_frame(finish(points, reference, post).motion, prepared)
