"""Rigid head motion of face markers: taken off before decomposition, put back after editing.

A face take mixes the expression with the head's rigid motion. Left in,
the head's turns and nods become components of their own and leak into
every other (a turn moves every marker). So, frame by frame, the rigid
transform that best carries a reference shape of the *stable* markers
(nose bridge, top of the forehead, temples: markers the expressions hardly
move) onto their positions in that frame is found by weighted Procrustes
(Kabsch: a weighted SVD of the cross-covariance, no scaling, no
reflection), and every marker is brought into the head's frame with its
inverse. After editing, the same transforms put the head motion back,
exactly (the one is the other's inverse to rounding).

Conventions: a marker ``p`` in the head's frame is at
``R[f] @ p + t[f]`` in frame ``f`` (column vectors; the synthetic takes'
``FaceTake.head`` is in the same convention). The head's frame is the
reference shape's: by default the stable markers' mean shape over the
take after a first alignment to frame 0, so a still head gives
transforms near frame 0's pose; pass ``reference`` (the rest positions of
the stable markers, e.g. on the face mesh) to get the transforms relative
to it.

Which markers are stable: the ``stable`` region of the marker set when it
has one (rtedit's layout names eight), the markers given, or, for a user's
own markers, the ones that move least relative to each other
(:func:`least_moving_markers`: rigid motion keeps the distances between
markers, so the markers whose mutual distances vary least ride on the
skull).

Noise: a rigid fit of a few markers per frame passes their noise into the
transform (0.3 mm on eight markers 3 to 13 cm apart: 0.21 degree RMS), and
a head turns slowly next to 120 frames a second, so by default the fitted
transforms are low-passed (:data:`SMOOTH_HZ`, zero phase, on the
quaternions and translations): on the built-in takes the rotation is then
within 0.06 to 0.07 degree RMS of the truth. ``smooth_hz=None`` keeps the
per-frame fit (exact on rigid, noiseless markers); the noise itself stays
in the markers brought into the head's frame, where it belongs.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion.point_motion import PointMotion

STABLE_REGION = "stable"
MIN_STABLE = 3
DEFAULT_STABLE_SHARE = 0.08  # of the markers, for an automatic choice (at least 4)
PAIR_FRAMES = 300            # frames sampled to rank markers by how rigidly they move together
NOISE_PERCENTILE = 2         # least_moving_markers: the distances' variation taken as noise alone
SMOOTH_HZ = 6.0              # the fitted head motion's low-pass (a head's turns and nods are slower)
SMOOTH_ORDER = 4             # Butterworth, run forwards and backwards


@dataclass(frozen=True, eq=False)
class HeadMotion:
    """Per-frame rigid transforms of the head.

    Attributes
    ----------
    rotations : ndarray of shape (n_frames, 3, 3)
    translations : ndarray of shape (n_frames, 3)
        A point ``p`` of the head's frame is at ``rotations[f] @ p + translations[f]``.
    stable : tuple of int
        Marker indices the transforms were fitted on.
    reference : ndarray of shape (n_stable, 3)
        The stable markers' shape in the head's frame.
    weights : ndarray of shape (n_stable,)
        Procrustes weight of each stable marker (sum 1).
    residual : ndarray of shape (n_frames,)
        Weighted RMS distance of the stable markers from the fitted reference
        shape per frame (the markers' units): how rigid the stable set was.
    """

    rotations: np.ndarray
    translations: np.ndarray
    stable: tuple
    reference: np.ndarray
    weights: np.ndarray
    residual: np.ndarray

    def __post_init__(self):
        r = np.array(self.rotations, dtype=np.float64)
        t = np.array(self.translations, dtype=np.float64)
        if r.ndim != 3 or r.shape[1:] != (3, 3) or t.shape != (r.shape[0], 3):
            raise MotionError(f"head motion needs rotations (frames, 3, 3) and translations (frames, 3), "
                              f"got {r.shape} and {t.shape}")
        for name, a in (("rotations", r), ("translations", t), ("reference", np.array(self.reference, float)),
                        ("weights", np.array(self.weights, float)), ("residual", np.array(self.residual, float))):
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "stable", tuple(int(i) for i in self.stable))

    @property
    def n_frames(self) -> int:
        return self.rotations.shape[0]

    def remove(self, positions: np.ndarray) -> np.ndarray:
        """Positions (n_frames, n_points, 3) in the head's frame: ``R^T (x - t)`` (NaN gaps stay NaN)."""
        x = self._check(positions)
        return np.einsum("fji,fpj->fpi", self.rotations, x - self.translations[:, None])

    def restore(self, positions: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`remove`: ``R p + t``."""
        p = self._check(positions)
        return np.einsum("fij,fpj->fpi", self.rotations, p) + self.translations[:, None]

    def frames(self, start: int, stop: int) -> "HeadMotion":
        """The transforms of frames ``start:stop``."""
        return replace(self, rotations=self.rotations[start:stop], translations=self.translations[start:stop],
                       residual=self.residual[start:stop])

    def rotation_vectors(self) -> np.ndarray:
        """Axis-angle vectors (n_frames, 3), radians."""
        from scipy.spatial.transform import Rotation
        return Rotation.from_matrix(self.rotations).as_rotvec()

    def angle_to(self, rotations: np.ndarray) -> np.ndarray:
        """Angle in degrees between these rotations and others of shape (n_frames, 3, 3), per frame."""
        diff = np.linalg.norm(np.asarray(rotations, dtype=np.float64) - self.rotations, axis=(1, 2))
        return np.degrees(2.0 * np.arcsin(np.clip(diff / (2.0 * np.sqrt(2.0)), 0.0, 1.0)))  # |R1 - R2| = 2√2 sin(θ/2)

    def _check(self, positions) -> np.ndarray:
        x = np.asarray(positions, dtype=np.float64)
        if x.ndim != 3 or x.shape[0] != self.n_frames or x.shape[2] != 3:
            raise MotionError(f"head motion of {self.n_frames} frames applied to positions of shape {x.shape}")
        return x


def kabsch(reference: np.ndarray, positions: np.ndarray, weights: np.ndarray) -> tuple:
    """Weighted least-squares rigid transforms carrying ``reference`` onto each frame.

    Minimises ``sum_i w[f, i] |R[f] reference[i] + t[f] - positions[f, i]|^2`` per frame.

    Parameters
    ----------
    reference : ndarray of shape (n, 3)
    positions : ndarray of shape (n_frames, n, 3)
        No NaN (give a NaN marker weight 0 and any finite value).
    weights : ndarray of shape (n_frames, n)
        Non-negative; at least three non-collinear markers with weight per frame.

    Returns
    -------
    rotations : ndarray of shape (n_frames, 3, 3)
        Proper rotations (determinant +1).
    translations : ndarray of shape (n_frames, 3)
    """
    w = weights / weights.sum(axis=1, keepdims=True)
    c_ref = w @ reference                                   # (F, 3)
    c_x = np.einsum("fs,fsi->fi", w, positions)
    a = reference[None] - c_ref[:, None]
    b = positions - c_x[:, None]
    h = np.einsum("fs,fsi,fsj->fij", w, a, b)               # sum_i w a_i b_i^T
    u, _, vt = np.linalg.svd(h)
    v = np.swapaxes(vt, 1, 2)
    d = np.sign(np.linalg.det(v @ np.swapaxes(u, 1, 2)))
    d[d == 0] = 1.0
    r = (v * np.stack([np.ones_like(d), np.ones_like(d), d], axis=-1)[:, None, :]) @ np.swapaxes(u, 1, 2)
    t = c_x - np.einsum("fij,fj->fi", r, c_ref)
    return r, t


def least_moving_markers(positions: np.ndarray, count: int | None = None) -> tuple:
    """The ``count`` markers whose distances to one another vary least over time.

    Rigid motion keeps distances, so markers on the skull keep theirs while
    the head turns, whatever the face does. Starting from every marker, the
    one whose distances to the others left vary most is dropped until
    ``count`` remain. A distance's variation is counted relative to its
    length (standard deviation over time / mean): a patch of neighbouring
    markers that an expression moves together (the forehead under a brow
    raise) keeps its small distances almost fixed, and would otherwise win
    over markers far apart on the skull, which fix a rotation far better.
    The variation that noise alone gives every distance (the
    :data:`NOISE_PERCENTILE` th percentile of them) is taken off first, so
    that noise does not count against two rigid markers close together.

    Parameters
    ----------
    positions : ndarray of shape (n_frames, n_markers, 3)
        May hold NaN gaps.
    count : int, optional
        Default 8 % of the markers, at least 4.

    Returns
    -------
    tuple of int
        Marker indices, ascending.
    """
    x = np.asarray(positions, dtype=np.float64)
    n = x.shape[1]
    if count is None:
        count = max(4, int(round(DEFAULT_STABLE_SHARE * n)))
    count = int(count)
    if not MIN_STABLE <= count <= n:
        raise MotionError(f"{count} stable markers asked for; need {MIN_STABLE} to the {n} there are")
    step = max(1, x.shape[0] // PAIR_FRAMES)
    s = x[::step]
    seen = ~np.isnan(s).any(axis=-1)
    usable = seen.sum(axis=0) >= 2
    if usable.sum() < count:
        raise MotionError(f"only {int(usable.sum())} markers are seen in two or more frames; "
                          f"{count} stable markers are needed")
    d = np.linalg.norm(s[:, :, None] - s[:, None, :], axis=-1)  # (F, n, n)
    with np.errstate(invalid="ignore", divide="ignore"):
        sd = np.nanstd(d, axis=0)
        floor = np.nanpercentile(sd[np.triu_indices(n, 1)], NOISE_PERCENTILE) ** 2  # what noise alone varies
        spread = np.sqrt(np.maximum(sd ** 2 - floor, 0.0)) / np.nanmean(d, axis=0)
    spread = np.where(np.isfinite(spread), spread, np.inf)
    np.fill_diagonal(spread, 0.0)
    alive = np.flatnonzero(usable)
    while alive.size > count:
        sub = spread[np.ix_(alive, alive)]
        score = (sub.sum(axis=1) - np.diag(sub)) / (alive.size - 1)
        alive = np.delete(alive, int(np.argmax(score)))
    return tuple(int(i) for i in alive)


def stable_markers(points: PointMotion, stable=None, count: int | None = None) -> tuple:
    """Indices of the markers to fit head motion on.

    Parameters
    ----------
    stable : None, "auto", or sequence of int or str
        ``None``: the ``stable`` region of ``points`` if it has one, else
        the least-moving markers; ``"auto"``: the least-moving markers;
        else marker indices or names.
    count : int, optional
        For the automatic choice (:func:`least_moving_markers`).
    """
    if stable is None and points.regions.get(STABLE_REGION):
        idx = points.regions[STABLE_REGION]
    elif stable is None or (isinstance(stable, str) and stable == "auto"):
        idx = least_moving_markers(points.positions, count)
    else:
        if isinstance(stable, str):
            stable = [s for s in stable.split(",") if s.strip()]
        idx = []
        for s in stable:
            if isinstance(s, str):
                name = s.strip()
                if name not in points.names:
                    raise MotionError(f"no marker named {name!r} for the stable set (the markers are "
                                      f"{', '.join(points.names[:6])}{', ...' if points.n_points > 6 else ''})")
                idx.append(points.names.index(name))
            else:
                i = int(s)
                if not 0 <= i < points.n_points:
                    raise MotionError(f"stable marker index {i} is outside 0..{points.n_points - 1}")
                idx.append(i)
    idx = tuple(sorted(set(int(i) for i in idx)))
    if len(idx) < MIN_STABLE:
        raise MotionError(f"head motion needs at least {MIN_STABLE} stable markers, got {len(idx)}")
    return idx


def _spans_a_plane(shape: np.ndarray) -> bool:
    s = np.linalg.svd(shape - shape.mean(axis=0), compute_uv=False)
    return s[0] > 0 and s[1] > 1e-3 * s[0]


def estimate_head_motion(points: PointMotion, stable=None, *, weights=None, reference=None,
                         count: int | None = None, smooth_hz: float | None = SMOOTH_HZ) -> HeadMotion:
    """The head's rigid motion per frame, by weighted Procrustes on the stable markers.

    Parameters
    ----------
    points : PointMotion
    stable : see :func:`stable_markers`
    weights : ndarray of shape (n_stable,), optional
        Weight of each stable marker (default equal): give a marker that
        the face moves a little (a temple under a jaw opening) less.
    reference : ndarray of shape (n_stable, 3), optional
        The stable markers' shape in the head's frame (e.g. rest positions
        on a mesh, or another take's ``HeadMotion.reference`` so that several
        takes share one head frame). Default: their mean shape over this take
        after a first alignment to its first frame where they are all seen.
    count : int, optional
        For the automatic choice of stable markers.
    smooth_hz : float or None
        Low-pass the per-frame transforms at this frequency (zero phase);
        ``None``, or a take too short or too coarse in time for it (below
        four samples a period), keeps the per-frame fit.

    Raises
    ------
    MotionError
        Fewer than three stable markers, stable markers on a line, or no
        frame that sees three of them.
    """
    idx = stable_markers(points, stable, count)
    x = points.positions[:, idx]
    seen = ~np.isnan(x).any(axis=-1)                        # (F, S)
    w0 = np.ones(len(idx)) if weights is None else np.asarray(weights, dtype=np.float64).reshape(-1)
    if w0.shape != (len(idx),) or not np.all(np.isfinite(w0)) or np.any(w0 < 0) or not w0.sum() > 0:
        raise MotionError(f"stable-marker weights must be {len(idx)} numbers >= 0, not all 0")
    w0 = w0 / w0.sum()
    w = seen * w0[None]
    valid = (w > 0).sum(axis=1) >= MIN_STABLE
    if not valid.any():
        raise MotionError(f"no frame sees {MIN_STABLE} of the stable markers")
    xf = np.where(seen[..., None], x, 0.0)
    if reference is None:
        full = np.flatnonzero(seen.all(axis=1) & valid)
        if not full.size:
            raise MotionError("no frame sees every stable marker: give a reference shape")
        ref = x[full[0]]
        r, t = kabsch(ref, xf[valid], w[valid])
        aligned = np.einsum("fji,fsj->fsi", r, xf[valid] - t[:, None])
        ws = seen[valid][..., None]
        ref = (aligned * ws).sum(axis=0) / np.maximum(ws.sum(axis=0), 1)
    else:
        ref = np.asarray(reference, dtype=np.float64)
        if ref.shape != (len(idx), 3) or not np.all(np.isfinite(ref)):
            raise MotionError(f"the reference shape must be ({len(idx)}, 3) finite positions, got {ref.shape}")
    if not _spans_a_plane(ref):
        raise MotionError("the stable markers lie on a line: head rotation about it cannot be found")
    n = points.n_frames
    rot = np.tile(np.eye(3), (n, 1, 1))
    tr = np.zeros((n, 3))
    rot[valid], tr[valid] = kabsch(ref, xf[valid], w[valid])
    if not valid.all():
        rot, tr = _fill_frames(rot, tr, valid)
    if smooth_hz is not None:
        rot, tr = _low_pass(rot, tr, points.fps, float(smooth_hz))
    fitted = np.einsum("fij,sj->fsi", rot, ref) + tr[:, None]
    err = np.where(seen, np.sum((fitted - xf) ** 2, axis=-1), 0.0)
    residual = np.sqrt(np.sum(w * err, axis=1) / np.maximum(w.sum(axis=1), 1e-300))
    return HeadMotion(rot, tr, idx, ref, w0, residual)


def _low_pass(rot: np.ndarray, tr: np.ndarray, fps: float, hz: float) -> tuple:
    """Rotations (F, 3, 3) and translations (F, 3) low-passed at ``hz`` (zero phase; quaternions with
    continuous signs, filtered and normalised); unchanged when the take is shorter than two periods of
    ``hz`` or ``hz`` is not below a quarter of ``fps``."""
    from scipy.signal import butter, sosfiltfilt
    from scipy.spatial.transform import Rotation
    if not 0 < hz < fps / 4:
        return rot, tr
    sos = butter(SMOOTH_ORDER, hz, fs=fps, output="sos")
    pad = int(np.ceil(2 * fps / hz))  # two periods, mirrored about the ends (odd extension)
    if rot.shape[0] <= pad:
        return rot, tr
    q = Rotation.from_matrix(rot).as_quat()
    flips = np.cumsum(np.r_[0, np.einsum("ij,ij->i", q[1:], q[:-1]) < 0]) % 2
    q = sosfiltfilt(sos, np.where(flips[:, None] == 1, -q, q), axis=0, padlen=pad)
    return (Rotation.from_quat(q / np.linalg.norm(q, axis=1, keepdims=True)).as_matrix(),
            sosfiltfilt(sos, tr, axis=0, padlen=pad))


def _fill_frames(rot: np.ndarray, tr: np.ndarray, valid: np.ndarray) -> tuple:
    """Transforms of frames that see too few stable markers, interpolated (ends held) from the others."""
    from scipy.spatial.transform import Rotation, Slerp
    t = np.arange(rot.shape[0])
    good = np.flatnonzero(valid)
    if good.size == 1:
        return np.broadcast_to(rot[good[0]], rot.shape).copy(), np.broadcast_to(tr[good[0]], tr.shape).copy()
    times = np.clip(t, good[0], good[-1])
    out_r = Slerp(good, Rotation.from_matrix(rot[good]))(times).as_matrix()
    out_t = np.stack([np.interp(times, good, tr[good, k]) for k in range(3)], axis=1)
    return out_r, out_t


def remove_head_motion(points: PointMotion, head: HeadMotion | None = None, **kwargs) -> tuple:
    """The markers in the head's frame and the head motion taken off.

    Parameters
    ----------
    head : HeadMotion, optional
        Default :func:`estimate_head_motion` ``(points, **kwargs)``.

    Returns
    -------
    stabilised : PointMotion
    head : HeadMotion
    """
    head = estimate_head_motion(points, **kwargs) if head is None else head
    return replace(points, positions=head.remove(points.positions)), head


def restore_head_motion(points: PointMotion, head: HeadMotion) -> PointMotion:
    """Put the head motion taken off by :func:`remove_head_motion` back (its exact inverse)."""
    return replace(points, positions=head.restore(points.positions))
