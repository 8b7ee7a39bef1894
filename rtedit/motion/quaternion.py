"""Quaternion arithmetic vectorised over leading dimensions.

Glossary (used throughout ``rtedit.motion``):

- Quaternions are unit quaternions stored scalar-first, ``(w, x, y, z)``,
  in arrays of shape ``(..., 4)`` (scipy's ``Rotation`` is scalar-last: roll
  the last axis at that boundary).
- Rotations act on column vectors: ``rotate(q, v)`` is ``R(q) @ v``, and
  ``mul(a, b)`` is the rotation ``R(a) @ R(b)`` (``b`` applied first).
- Euler orders are strings of axis letters in the order the BVH file lists
  the channels, e.g. ``"ZYX"``; the rotation is ``R_Z @ R_Y @ R_X``
  (intrinsic, as scipy's upper-case sequences).
- Angles are radians unless a name says ``deg``.
"""

from __future__ import annotations

import numpy as np


def identity(shape: tuple[int, ...] = ()) -> np.ndarray:
    """Identity quaternions of shape ``shape + (4,)``."""
    q = np.zeros(tuple(shape) + (4,))
    q[..., 0] = 1.0
    return q


def normalize(q: np.ndarray) -> np.ndarray:
    """Unit quaternions; zero quaternions become the identity."""
    q = np.asarray(q, dtype=np.float64)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    out = np.where(n > 1e-12, q / np.where(n > 1e-12, n, 1.0), 0.0)
    out[..., 0] = np.where(n[..., 0] > 1e-12, out[..., 0], 1.0)
    return out


def conjugate(q: np.ndarray) -> np.ndarray:
    """Inverse of unit quaternions."""
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a * b`` (apply ``b``, then ``a``), broadcasting."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b), -1, 0)
    return np.stack([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ], axis=-1)


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` of shape ``(..., 3)`` by ``q`` of shape ``(..., 4)``."""
    q = np.asarray(q)
    v = np.asarray(v)
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of shape ``(..., 3, 3)``."""
    w, x, y, z = np.moveaxis(np.asarray(q), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def from_matrix(m: np.ndarray) -> np.ndarray:
    """Quaternions (``w >= 0``) from rotation matrices of shape ``(..., 3, 3)`` (Shepperd's method)."""
    m = np.asarray(m, dtype=np.float64)
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    trace = m00 + m11 + m22
    # Four candidate formulas; each is well conditioned where its pivot is largest.
    cand = np.stack([
        np.stack([1 + trace, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1),
        np.stack([m[..., 2, 1] - m[..., 1, 2], 1 + m00 - m11 - m22, m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], -1),
        np.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0], 1 - m00 + m11 - m22, m[..., 1, 2] + m[..., 2, 1]], -1),
        np.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1], 1 - m00 - m11 + m22], -1),
    ], -2)
    pivot = np.argmax(np.stack([trace, m00, m11, m22], -1), axis=-1)
    q = np.take_along_axis(cand, pivot[..., None, None], axis=-2)[..., 0, :]
    return canonical(normalize(q))


def from_euler(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """Quaternions from Euler angles in degrees.

    Parameters
    ----------
    angles_deg : ndarray of shape (..., len(order))
        Angles in the order the axes are listed.
    order : str
        Axis letters, e.g. ``"ZYX"``; intrinsic (BVH) convention.
    """
    angles_deg = np.asarray(angles_deg, dtype=np.float64)
    shape = angles_deg.shape[:-1]
    half = np.ascontiguousarray(np.moveaxis(angles_deg, -1, 0)) * (np.pi / 360.0)
    cos, sin = np.cos(half), np.sin(half)
    q = [np.ones(shape), np.zeros(shape), np.zeros(shape), np.zeros(shape)]
    for k, axis in enumerate(order.upper()):
        # Intrinsic: R = R_first @ R_second @ ..., so compose left to right; q * (c + s e_axis).
        c, s = cos[k], sin[k]
        w, x, y, z = q
        if axis == "X":
            q = [w * c - x * s, x * c + w * s, y * c + z * s, z * c - y * s]
        elif axis == "Y":
            q = [w * c - y * s, x * c - z * s, y * c + w * s, z * c + x * s]
        else:
            q = [w * c - z * s, x * c + y * s, y * c - x * s, z * c + w * s]
    return np.stack(q, axis=-1)


def to_euler(q: np.ndarray, order: str) -> np.ndarray:
    """Euler angles in degrees (principal branch, middle angle in [-90, 90]) of shape ``(..., 3)``.

    ``order`` must have three distinct axes (Tait-Bryan). At gimbal lock the
    third angle is set to 0. Use :func:`to_euler_continuous` for a time series.
    """
    i, j, k = ("XYZ".index(a) for a in order.upper())
    if len({i, j, k}) != 3:
        raise ValueError(f"Euler order {order!r} must name three different axes")
    s = 1.0 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    r = to_matrix(normalize(q))
    cos_b = np.hypot(r[..., i, i], r[..., i, j])
    b = np.arctan2(s * r[..., i, k], cos_b)
    locked = cos_b < 1e-9
    a = np.where(locked, np.arctan2(s * r[..., k, j], r[..., j, j]), np.arctan2(-s * r[..., j, k], r[..., k, k]))
    c = np.where(locked, 0.0, np.arctan2(-s * r[..., i, j], r[..., i, i]))
    return np.degrees(np.stack([a, b, c], axis=-1))


def to_euler_continuous(q: np.ndarray, order: str) -> np.ndarray:
    """Euler angles in degrees along the first axis (time) without jumps.

    For every frame this picks, among the two Euler solutions of the
    rotation and their 360-degree shifts, the one closest to the previous
    frame, so no channel jumps by 180 degrees or more between frames when
    the rotation itself moves smoothly.

    Parameters
    ----------
    q : ndarray of shape (n_frames, ..., 4)
    order : str
        Three distinct axis letters.

    Returns
    -------
    ndarray of shape (n_frames, ..., 3)
    """
    a = to_euler(q, order)
    # The second solution of a Tait-Bryan triple: (a0 + 180, 180 - a1, a2 + 180).
    b = np.stack([a[..., 0] + 180.0, 180.0 - a[..., 1], a[..., 2] + 180.0], axis=-1)
    out = np.empty_like(a)
    out[0] = a[0]
    for t in range(1, a.shape[0]):
        prev = out[t - 1]
        ca = a[t] + 360.0 * np.round((prev - a[t]) / 360.0)
        cb = b[t] + 360.0 * np.round((prev - b[t]) / 360.0)
        da = np.abs(ca - prev).sum(axis=-1, keepdims=True)
        db = np.abs(cb - prev).sum(axis=-1, keepdims=True)
        out[t] = np.where(da <= db, ca, cb)
    return out


def canonical(q: np.ndarray) -> np.ndarray:
    """The representative with ``w >= 0`` of each rotation."""
    return np.where(q[..., :1] < 0, -q, q)


def make_continuous(q: np.ndarray, reference: np.ndarray | None = None) -> np.ndarray:
    """Flip signs along the first axis so consecutive quaternions agree.

    Parameters
    ----------
    q : ndarray of shape (n_frames, ..., 4)
    reference : ndarray of shape (..., 4), optional
        The first frame is put in the hemisphere of ``reference`` (use one
        shared reference when clips are joined); default: ``w >= 0``.
    """
    q = np.array(q, dtype=np.float64)
    ref = identity(q.shape[1:-1]) if reference is None else np.asarray(reference)
    first_dot = np.sum(q[0] * ref, axis=-1, keepdims=True)
    q[0] = np.where(first_dot < 0, -q[0], q[0])
    dots = np.sum(q[1:] * q[:-1], axis=-1)
    flips = np.cumsum(dots < 0, axis=0) % 2 == 1
    q[1:] = np.where(flips[..., None], -q[1:], q[1:])
    return q


def angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Geodesic angle in radians between rotations ``a`` and ``b``."""
    rel = mul(conjugate(normalize(a)), normalize(b))
    # atan2 keeps full precision for tiny angles, where arccos(w) loses half the digits.
    return 2.0 * np.arctan2(np.linalg.norm(rel[..., 1:], axis=-1), np.abs(rel[..., 0]))


def between_vectors(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Shortest-arc rotations taking directions ``a`` to ``b`` (shape ``(..., 3)``).

    Antiparallel pairs turn by 180 degrees about an axis perpendicular to
    ``a``; zero vectors give the identity.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    na = np.linalg.norm(a, axis=-1, keepdims=True)
    nb = np.linalg.norm(b, axis=-1, keepdims=True)
    ok = (na > 1e-12) & (nb > 1e-12)
    a = a / np.where(ok, na, 1.0)
    b = b / np.where(ok, nb, 1.0)
    w = 1.0 + np.sum(a * b, axis=-1, keepdims=True)
    xyz = np.cross(a, b)
    opposite = w[..., 0] < 1e-9
    if np.any(opposite):
        helper = np.where(np.abs(a[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        axis = np.cross(a, helper)
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        xyz = np.where(opposite[..., None], axis, xyz)
        w = np.where(opposite[..., None], 0.0, w)
    q = normalize(np.concatenate([w, xyz], axis=-1))
    return np.where(ok, q, identity(q.shape[:-1]))


def about_axis(angle: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Rotations by ``angle`` (radians, shape ``(...)``) about unit ``axis`` (3,)."""
    angle = np.asarray(angle, dtype=np.float64)[..., None]
    axis = np.asarray(axis, dtype=np.float64)
    return np.concatenate([np.cos(angle / 2), np.sin(angle / 2) * axis], axis=-1)


def log(q: np.ndarray) -> np.ndarray:
    """Rotation vectors (axis times angle, radians) of shape ``(..., 3)``."""
    q = canonical(normalize(q))
    v = q[..., 1:]
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(s, q[..., :1])
    scale = np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 2.0)
    return v * scale


def exp(r: np.ndarray) -> np.ndarray:
    """Quaternions from rotation vectors of shape ``(..., 3)``."""
    r = np.asarray(r, dtype=np.float64)
    angle = np.linalg.norm(r, axis=-1, keepdims=True)
    half = angle / 2.0
    sinc = np.where(angle > 1e-12, np.sin(half) / np.where(angle > 1e-12, angle, 1.0), 0.5)
    return np.concatenate([np.cos(half), r * sinc], axis=-1)


def slerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Spherical interpolation from ``a`` to ``b`` by ``t`` (broadcast on ``(...)``)."""
    t = np.asarray(t, dtype=np.float64)[..., None]
    dot = np.sum(a * b, axis=-1, keepdims=True)
    b = np.where(dot < 0, -b, b)
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    sin = np.sin(theta)
    small = sin < 1e-6
    wa = np.where(small, 1.0 - t, np.sin((1.0 - t) * theta) / np.where(small, 1.0, sin))
    wb = np.where(small, t, np.sin(t * theta) / np.where(small, 1.0, sin))
    return normalize(wa * a + wb * b)
