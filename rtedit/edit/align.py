"""Time alignment of two motions by dynamic time warping on one degree of freedom (6.8).

The signal is one BVH channel (``JOINT:CHANNEL``, default the left hip's
flexion ``LeftUpLeg:Xrotation``), z-normalised, matched under a
Sakoe-Chiba band by dtaidistance's C implementation.
"""

from __future__ import annotations

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion.channels import channel_values
from rtedit.motion.dtw import warping_path
from rtedit.motion.motion import Motion

DEFAULT_DOF = "LeftUpLeg:Xrotation"


def dof_signal(motion: Motion, dof: str) -> np.ndarray:
    """One channel of a motion over time (degrees for rotations, continuous).

    Parameters
    ----------
    dof : str
        ``JOINT:CHANNEL``, e.g. ``LeftUpLeg:Xrotation`` or ``Hips:Yposition``.
    """
    joint, _, channel = dof.partition(":")
    sk = motion.skeleton
    j = sk.index(joint)
    if channel not in sk.channels[j]:
        raise MotionError(f"joint {joint!r} has no channel {channel!r} (it has {', '.join(sk.channels[j]) or 'none'})")
    col = sum(len(c) for c in sk.channels[:j]) + sk.channels[j].index(channel)
    return channel_values(motion)[:, col]


def dof_choices(motion: Motion) -> list[str]:
    """Every ``JOINT:CHANNEL`` a motion has, for a picker."""
    sk = motion.skeleton
    return [f"{sk.names[j]}:{c}" for j in range(sk.n_joints) for c in sk.channels[j]]


def _znorm(x: np.ndarray) -> np.ndarray:
    s = x.std()
    return (x - x.mean()) / (s if s > 1e-12 else 1.0)


def warp(a: np.ndarray, b: np.ndarray, band: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """DTW between two signals.

    Parameters
    ----------
    a : ndarray of shape (n_a,)
    b : ndarray of shape (n_b,)
    band : int, optional
        Sakoe-Chiba window half-width in frames (:func:`rtedit.motion.dtw.band`).

    Returns
    -------
    b_at_a : ndarray of shape (n_a,)
        For each frame of ``a``, the matching (fractional) frame of ``b``.
    a_at_b : ndarray of shape (n_b,)
        For each frame of ``b``, the matching frame of ``a``.
    """
    a = _znorm(np.asarray(a, dtype=np.float64))
    b = _znorm(np.asarray(b, dtype=np.float64))
    path = warping_path(a, b, band)
    b_at_a = np.bincount(path[:, 0], weights=path[:, 1], minlength=a.size) / np.bincount(path[:, 0], minlength=a.size)
    a_at_b = np.bincount(path[:, 1], weights=path[:, 0], minlength=b.size) / np.bincount(path[:, 1], minlength=b.size)
    return b_at_a, a_at_b


def sample_rows(x: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """Rows of ``x`` (frames x dims) at fractional frame numbers, linearly interpolated."""
    f = np.clip(np.asarray(frames, dtype=np.float64), 0, x.shape[0] - 1)
    i0 = np.floor(f).astype(int)
    i1 = np.minimum(i0 + 1, x.shape[0] - 1)
    a = (f - i0).reshape((-1,) + (1,) * (x.ndim - 1))
    return x[i0] * (1 - a) + x[i1] * a
