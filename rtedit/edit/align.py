"""Time alignment of two motions by dynamic time warping on one degree of freedom (6.8).

The signal is, by default, a derived one: ``left_thigh``, the angle of the
left thigh (hip to knee, found by role) in the body's sagittal plane, so
that it means the same on every rig (a raw channel such as
``LeftUpLeg:Xrotation`` is flexion on CMU rigs and something else on rigs
whose rest bones lie along X). ``JOINT:CHANNEL`` still picks one BVH channel;
JOINT may also be a role (``left_hip:Xrotation``). The signal is
z-normalised and matched under a Sakoe-Chiba band by dtaidistance's C
implementation.
"""

from __future__ import annotations

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion.channels import channel_values
from rtedit.motion.dtw import warping_path
from rtedit.motion.motion import Motion

DERIVED_DOFS = ("left_thigh", "right_thigh")
DEFAULT_DOF = "left_thigh"


def thigh_angle(motion: Motion, side: str = "left") -> np.ndarray:
    """The thigh's angle in the body's sagittal plane, degrees, shape (n_frames,).

    0 when the thigh hangs straight down, positive when the knee is in front
    of the hip (forward is the facing from the hips, frame by frame).
    """
    from rtedit.motion.facing import headings_from_positions
    from rtedit.motion.kinematics import positions
    from rtedit.motion.roles import roles_of
    p = positions(motion)
    hip, knee = roles_of(motion.skeleton, p[0]).require(f"{side}_hip", f"{side}_knee",
                                                        purpose="for the time-warp signal")
    h = headings_from_positions(motion.skeleton, p)
    forward = np.stack([np.sin(h), np.zeros_like(h), np.cos(h)], axis=-1)
    d = p[:, knee] - p[:, hip]
    return np.degrees(np.unwrap(np.arctan2(np.sum(d * forward, -1), -d[:, 1])))


def dof_signal(motion: Motion, dof: str) -> np.ndarray:
    """One degree of freedom of a motion over time (degrees for rotations, continuous).

    Parameters
    ----------
    dof : str
        ``left_thigh`` / ``right_thigh`` (:func:`thigh_angle`), or
        ``JOINT:CHANNEL``, e.g. ``LeftUpLeg:Xrotation``, ``Hips:Yposition``
        or, by role, ``left_hip:Xrotation``.
    """
    if dof in DERIVED_DOFS:
        return thigh_angle(motion, dof.split("_")[0])
    joint, _, channel = dof.partition(":")
    sk = motion.skeleton
    if not channel:
        raise MotionError(f"time-warp signal {dof!r}: give {' or '.join(DERIVED_DOFS)} or JOINT:CHANNEL")
    if joint not in sk.names:
        from rtedit.motion.roles import ALL_ROLES, roles_of
        if joint in ALL_ROLES:
            j = roles_of(sk).require(joint, purpose=f"for the time-warp signal {dof!r}")[0]
            joint = sk.names[j]
    j = sk.index(joint)
    if channel not in sk.channels[j]:
        raise MotionError(f"joint {joint!r} has no channel {channel!r} (it has {', '.join(sk.channels[j]) or 'none'})")
    col = sum(len(c) for c in sk.channels[:j]) + sk.channels[j].index(channel)
    return channel_values(motion)[:, col]


def dof_choices(motion: Motion) -> list[str]:
    """The derived signals, then every ``JOINT:CHANNEL`` a motion has, for a picker."""
    sk = motion.skeleton
    return list(DERIVED_DOFS) + [f"{sk.names[j]}:{c}" for j in range(sk.n_joints) for c in sk.channels[j]]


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
