"""Rig output: per frame, the ARKit-style expression weights that best explain the markers.

With the rest markers ``X0`` and each shape's marker offsets ``D_e`` (the
shape's delta at the marker vertices), frame ``t``'s weights solve the
bounded least-squares problem

    min_w | X(t) - X0 - sum_e w_e D_e |^2     with 0 <= w_e <= 1

(non-negative least squares with an upper bound), by an active-set method on
the normal equations (bounded-variable least squares, Stark and Parker),
started from the previous frame's active set: about 1.5 ms a frame for 55
shapes and 109 markers, some 25 times faster than scipy's ``lsq_linear``
(``method='bvls'``), which serves as the fallback. Where the markers carry a
rigid head motion, ``head_motion=True`` fits it with the weights (a small
turn and shift as six more unknowns, by Gauss-Newton rounds).

:func:`write_weights_csv` writes the weights with one column per shape, so
that an edited performance drives any ARKit-compatible rig in another tool.
"""

from __future__ import annotations

import os

import numpy as np

from rtedit.errors import MotionError


def _box_lsq(g, c, lo, hi, w, free, tol: float, max_iter: int):
    """min 0.5 w'Gw - c'w over lo <= w <= hi (bounds may be infinite) from a feasible ``w`` whose
    variables off ``free`` sit on a bound. Returns (w, free, converged)."""
    n = len(c)
    for _ in range(max_iter):
        for _ in range(n + 1):  # minimise over the free variables, stepping back onto a bound when one is crossed
            f = np.flatnonzero(free)
            z = w.copy()
            if len(f):
                fixed = np.flatnonzero(~free)
                rhs = c[f] - (g[np.ix_(f, fixed)] @ w[fixed] if len(fixed) else 0.0)
                z[f] = np.linalg.solve(g[np.ix_(f, f)], rhs)
            out = (z[f] < lo[f]) | (z[f] > hi[f])
            if not out.any():
                w = z
                break
            d = z[f] - w[f]
            with np.errstate(divide="ignore", invalid="ignore"):
                limit = np.where(d < 0, (lo[f] - w[f]) / d, np.where(d > 0, (hi[f] - w[f]) / d, np.inf))
            alpha = float(np.clip(limit[out].min(), 0.0, 1.0))
            w[f] = np.clip(w[f] + alpha * d, lo[f], hi[f])
            at_lo = np.isfinite(lo[f]) & (w[f] - lo[f] <= 1e-14 * (1.0 + np.abs(lo[f])))
            at_hi = np.isfinite(hi[f]) & (hi[f] - w[f] <= 1e-14 * (1.0 + np.abs(hi[f])))
            hit = out & (limit <= alpha + 1e-15) | at_lo | at_hi
            idx = f[hit]
            w[idx] = np.where(np.abs(w[idx] - lo[idx]) <= np.abs(hi[idx] - w[idx]), lo[idx], hi[idx])
            free[idx] = False
        grad = g @ w - c
        wants = np.where(~free & (w == lo), -grad, np.where(~free & (w == hi), grad, 0.0))
        j = int(np.argmax(wants))
        if wants[j] <= tol:
            return w, free, True
        free[j] = True
    return w, free, False


def _bounds(lo, hi, n):
    lo = np.broadcast_to(np.asarray(lo, dtype=np.float64), (n,)).copy()
    hi = np.broadcast_to(np.asarray(hi, dtype=np.float64), (n,)).copy()
    if (lo > hi).any() or np.isnan(lo).any() or np.isnan(hi).any():
        raise MotionError("bounds must have lo <= hi")
    return lo, hi


def _start(lo, hi):
    """A feasible start: unbounded variables at 0, the others on their lower (else upper) bound."""
    return np.where(np.isfinite(lo), lo, np.where(np.isfinite(hi), hi, 0.0))


def bounded_least_squares(a: np.ndarray, b: np.ndarray, lo=0.0, hi=1.0, *, ridge: float = 1e-13) -> np.ndarray:
    """Each row of ``b`` fitted as ``a @ w`` with ``lo <= w <= hi`` (default every ``w`` in 0..1).

    Parameters
    ----------
    a : ndarray of shape (n_equations, n_unknowns)
    b : ndarray of shape (n_rows, n_equations)
    lo, hi : float or ndarray of shape (n_unknowns,)
        Bounds, which may be infinite.
    ridge : float
        Relative Tikhonov term (times the mean diagonal of ``a'a``) that
        keeps shapes the markers cannot tell apart from making the problem
        singular; small enough not to move a determined answer.

    Returns
    -------
    ndarray of shape (n_rows, n_unknowns)
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.atleast_2d(np.asarray(b, dtype=np.float64))
    n = a.shape[1]
    lo, hi = _bounds(lo, hi, n)
    g = a.T @ a
    g += ridge * max(float(np.trace(g)) / n, 1e-300) * np.eye(n)
    out = np.zeros((len(b), n))
    w = _start(lo, hi)
    for k, c in enumerate(b @ a):
        w = _solve(g, c, lo, hi, w, a, b[k])
        out[k] = w
    return out


def _solve(g, c, lo, hi, w, a, b):
    """One bounded least-squares problem, started from the previous answer and its active set (the
    variables on a bound); the fallback is scipy's BVLS on ``a``, ``b``."""
    tol = 1e-12 * (float(np.abs(c).max()) + float(np.abs(g).max()))
    w0 = np.clip(w, lo, hi)
    free0 = ~((w0 == lo) | (w0 == hi))  # the previous answer's active set; an infinite bound is never met
    w, _, ok = _box_lsq(g, c, lo, hi, w0, free0, tol, 4 * len(c) + 10)
    if not ok:  # never seen; the library's solver as a fallback
        from scipy.optimize import lsq_linear
        w = lsq_linear(a, b, bounds=(lo, hi), method="bvls").x
    return w


class ExpressionFitter:
    """Fits expression weights to markers on a face with linear expression shapes.

    Parameters
    ----------
    face : FaceMesh
        Neutral vertices and ``expression_deltas`` (:mod:`rtedit.face.ict`).
    marker_vertices : ndarray of int, shape (n_markers,)
    names : sequence of str, optional
        The shapes to fit (default all of the face's).
    rigid : sequence of int, optional
        Markers that ride on the skull (the stable ones of rtedit's
        layout): they move with the head only, whatever the face does.
    """

    def __init__(self, face, marker_vertices, names=None, rigid=()):
        mk = np.asarray(marker_vertices, dtype=np.int64)
        if mk.ndim != 1 or len(mk) == 0 or mk.min() < 0 or mk.max() >= face.n_vertices:
            raise MotionError(f"marker_vertices must be vertex indices in 0..{face.n_vertices - 1}")
        self.face = face
        self.names = tuple(face.expression_names) if names is None else tuple(str(n) for n in names)
        self.shape_index = np.array([face.expression_index(n) for n in self.names], dtype=np.int64)
        self.marker_vertices = mk
        self.rest_markers = face.vertices[mk]
        d = np.asarray(face.expression_deltas, dtype=np.float64)[self.shape_index][:, mk]  # (shapes, m, 3)
        d[:, list(rigid)] = 0.0  # markers on the skull: no shape moves them
        self.basis = d.reshape(len(self.names), -1).T                                    # (3m, shapes)

    def fit(self, markers, *, head_motion: bool = False, rigid_weights=None, rounds: int = 8,
            return_head: bool = False):
        """Weights per frame (n_frames, n_shapes) for markers (n_frames, n_markers, 3).

        With ``head_motion``, the frame's rigid motion is fitted with the
        weights: a Procrustes fit onto the neutral face (weighted by
        ``rigid_weights``, e.g. the stable markers') to start, then Gauss-Newton
        rounds in which a small turn and shift of the frame are six more
        unknowns (unbounded) of the same least-squares problem, until they
        vanish (at most ``rounds``). ``return_head`` also gives the
        (n_frames, 4, 4) transforms from the face's frame to the markers'.
        """
        from rtedit.face.rbf import similarity_procrustes
        x = np.asarray(markers, dtype=np.float64)
        if x.ndim == 2:
            x = x[None]
        m = len(self.marker_vertices)
        if x.ndim != 3 or x.shape[1:] != (m, 3):
            raise MotionError(f"markers must have shape (frames, {m}, 3), got {np.shape(markers)}")
        if not np.isfinite(x).all():
            raise MotionError("marker positions must be finite (fill the gaps first)")
        head = np.tile(np.eye(4), (len(x), 1, 1))
        if not head_motion:
            weights = bounded_least_squares(self.basis, (x - self.rest_markers).reshape(len(x), -1))
            return (weights, head) if return_head else weights
        wts = None if rigid_weights is None else np.asarray(rigid_weights, dtype=np.float64)
        if wts is not None and (wts.shape != (m,) or (wts < 0).any() or wts.sum() <= 0):
            raise MotionError(f"rigid_weights must be {m} weights >= 0, not all 0")
        weights = np.zeros((len(x), len(self.names)))
        s_ = len(self.names)
        lo = np.r_[np.zeros(s_), np.full(6, -np.inf)]
        hi = np.r_[np.ones(s_), np.full(6, np.inf)]
        bb = self.basis.T @ self.basis
        ridge = 1e-13 * float(np.trace(bb)) / s_
        w = _start(lo, hi)
        eye = np.eye(3)
        for f in range(len(x)):
            _, r, t = similarity_procrustes(x[f], self.rest_markers, wts, scaling=False)  # x -> face frame
            for _ in range(rounds):
                y = x[f] @ r.T + t
                c0 = y.mean(0)
                # Columns: the shapes, then a small turn about each axis through c0 and a shift along it.
                rigid = np.stack([np.cross(eye[k], y - c0).ravel() for k in range(3)] +
                                 [np.tile(eye[k], m) for k in range(3)], axis=1)
                a_ = np.hstack([self.basis, -rigid])
                g = a_.T @ a_
                g[:s_, :s_] = bb
                g[np.arange(s_), np.arange(s_)] += ridge
                rhs = (y - self.rest_markers).ravel()
                w = _solve(g, rhs @ a_, lo, hi, w, a_, rhs)
                turn, shift = w[s_:s_ + 3], w[s_ + 3:]
                q = _rotation(turn)
                r, t = q @ r, q @ (t - c0) + c0 + shift
                if np.abs(turn).max() < 1e-13 and np.abs(shift).max() < 1e-13:
                    break
            weights[f] = w[:s_]
            head[f, :3, :3], head[f, :3, 3] = r.T, -r.T @ t
        return (weights, head) if return_head else weights

    def markers(self, weights) -> np.ndarray:
        """The model's markers for weights (n_frames, n_shapes) -> (n_frames, n_markers, 3)."""
        w = np.atleast_2d(np.asarray(weights, dtype=np.float64))
        return self.rest_markers + (w @ self.basis.T).reshape(len(w), -1, 3)

    def mesh(self, weights) -> np.ndarray:
        """The face for weights (n_frames, n_shapes) -> (n_frames, n_vertices, 3)."""
        w = np.atleast_2d(np.asarray(weights, dtype=np.float64))
        full = np.zeros((len(w), len(self.face.expression_names)))
        full[:, self.shape_index] = w
        return self.face.deform(full)


def _rotation(v: np.ndarray) -> np.ndarray:
    """The rotation matrix of a rotation vector (Rodrigues)."""
    angle = float(np.linalg.norm(v))
    if angle < 1e-300:
        return np.eye(3)
    k = v / angle
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * kx + (1.0 - np.cos(angle)) * kx @ kx


def fit_expression_weights(face, marker_vertices, markers, names=None, **options) -> np.ndarray:
    """:meth:`ExpressionFitter.fit` in one call."""
    return ExpressionFitter(face, marker_vertices, names).fit(markers, **options)


def write_weights_csv(path: str | os.PathLike, names, weights, fps: float, *, force: bool = False,
                      inputs: tuple = ()) -> None:
    """Write expression weights as CSV: ``frame,time,<one column per shape>``, a row per frame.

    ``frame`` counts from 0, ``time`` is in seconds (``frame / fps``), each
    weight has 6 decimals. The file is written atomically, never over an
    input, and over an existing file only with ``force``.
    """
    from rtedit.io.safe_write import write_text
    names = [str(n) for n in names]
    w = np.asarray(weights, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != len(names):
        raise MotionError(f"weights must have shape (frames, {len(names)}), got {w.shape}")
    if not np.isfinite(w).all():
        raise MotionError("weights must be finite")
    if not (np.isfinite(fps) and fps > 0):
        raise MotionError(f"frame rate must be positive, got {fps}")
    bad = [n for n in names if not n or any(ch in n for ch in ',"\n\r')]
    if bad:
        raise MotionError(f"shape name {bad[0]!r} cannot be a CSV column name")
    lines = ["frame,time," + ",".join(names)]
    for f, row in enumerate(w):
        lines.append(f"{f},{f / fps:.6f}," + ",".join(f"{v:.6f}" for v in row))
    write_text(path, "\n".join(lines) + "\n", force=force, inputs=inputs)
