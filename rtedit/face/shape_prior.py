"""The face's own expression shapes as a prior for the marker-to-mesh map.

A face that comes with expression shapes (the ICT face's 55) knows how its
skin moves: an interpolation whose covariance is made of those shapes
predicts the whole mesh from a few markers far better than any distance
kernel, as long as the motion is one the shapes can make. As a matrix::

    W_shapes = (G G_m^T * T) S + P S_drift     (n_vertices, n_markers)

the universal kriging of each coordinate with the covariance ``G G^T``
(``G``: (n_vertices, 3 * n_shapes), the x, y and z offsets of every shape,
so one ``W`` serves all three coordinates) tapered by a Gaussian of the
distance, ``T = exp(-(d / taper)^2)`` (a product of two covariances, so a
covariance: it keeps a marker from explaining far skin through a shape that
happens to move both, which is what goes wrong when the motion is not one
the shapes make), with a ridge on the markers and an affine drift.
:func:`rtedit.face.rbf.opening_aware_weights` uses it with the
opening-aware map on what it leaves at the markers::

    W = W_open + b (W_shapes - W_open W_shapes[markers])

which is still exact at the markers (``W_open`` is) and for affine motion
(both reproduce it, so the residual is zero), and which is the
opening-aware map alone where ``b = 0``: outside the region where the shapes
are trusted (the ICT face's narrow face area), ``b`` rising smoothly from
its border to 1 at ``fade`` inside it.

Motion the shapes cannot make is left to the opening-aware map, but the
prior then predicts part of it wrongly: the taper and the ridge set the
balance (shorter or larger: closer to the opening-aware map);
``benchmarks/bench_face_rbf.py`` measures both, with the motion's own shapes
taken out of the prior.
"""

from __future__ import annotations

import numpy as np

from rtedit.errors import MotionError
from rtedit.face.rbf import _affine_system, _distances, _smoothstep, edge_graph

# Chosen by measurement (benchmarks/bench_face_rbf.py); lengths in units of the region's diagonal (27 cm on the
# ICT face's narrow area), so that they hold for a mesh in any unit.
RIDGE = 0.003  # ridge on the markers, times the mean of the shape covariance's diagonal there
TAPER = 0.37   # range of the Gaussian taper
FADE = 0.05    # b rises from 0 at the region's border to 1 this far inside


class ShapePrior:
    """Expression shapes of a mesh, ready to make the prior's ``W`` for any marker set.

    Parameters
    ----------
    vertices, triangles : ndarray of shape (n_vertices, 3) and (n_triangles, 3)
        The rest mesh (its triangles give surface distances to the region's border).
    shapes : ndarray of shape (n_shapes, n_vertices, 3)
        Offsets of each expression shape at weight 1.
    region : index array, optional
        Vertices where the shapes are trusted (default: all).
    ridge, taper : float
        See :data:`RIDGE` and :data:`TAPER` (``taper`` in units of the region's diagonal).
    """

    def __init__(self, vertices, triangles, shapes, *, region=None, ridge: float = RIDGE, taper: float = TAPER):
        from scipy.sparse.csgraph import dijkstra
        v = np.asarray(vertices, dtype=np.float64)
        d = np.asarray(shapes, dtype=np.float64)
        if d.ndim != 3 or d.shape[1:] != v.shape or not np.isfinite(d).all():
            raise MotionError(f"shapes must be finite with shape (n_shapes, {len(v)}, 3), got {d.shape}")
        if not (ridge > 0 and taper > 0):
            raise MotionError(f"the ridge and the taper must be positive, got {ridge} and {taper}")
        self.vertices = v
        self.ridge = float(ridge)
        self.basis = np.ascontiguousarray(np.moveaxis(d, 2, 0).reshape(-1, len(v)).T)  # (n, 3 * n_shapes)
        self.blend = np.ones(len(v))
        inside = np.zeros(len(v), dtype=bool)
        inside[np.arange(len(v)) if region is None else np.asarray(region, dtype=np.int64)] = True
        box = v[inside]
        diagonal = float(np.linalg.norm(box.max(0) - box.min(0)))
        self.taper = taper * diagonal
        if not inside.all():
            fade = FADE * diagonal
            dist = dijkstra(edge_graph(v, np.asarray(triangles)), indices=np.flatnonzero(~inside), min_only=True)
            self.blend = np.where(inside, _smoothstep(dist / fade), 0.0)

    @classmethod
    def of_face(cls, face, **kw) -> "ShapePrior":
        """The prior of a :class:`rtedit.face.ict.FaceMesh`: its shapes, trusted on the narrow face area."""
        return cls(face.vertices, face.triangles, face.expression_deltas,
                   region=np.arange(face.narrow_face_vertex_count), **kw)

    def weights(self, marker_vertices, rows=None) -> np.ndarray:
        """``W_shapes`` (len(rows), n_markers) for markers on ``marker_vertices``, at the vertices ``rows``
        (default all).

        Exact for affine motion of the markers; not exact at them (the ridge).
        """
        mk = np.asarray(marker_vertices, dtype=np.int64)
        gm = self.basis[mk]
        c = gm @ gm.T * np.exp(-(_distances(self.vertices[mk], self.vertices[mk]) / self.taper) ** 2)
        scale = float(np.trace(c)) / len(mk)
        if scale <= 0:
            raise MotionError("no expression shape moves any marker: the shape prior has nothing to say")
        s = _affine_system(c + self.ridge * scale * np.eye(len(mk)), self.vertices[mk])
        m = len(mk)
        at = self.vertices if rows is None else self.vertices[rows]
        basis = self.basis if rows is None else self.basis[rows]
        cross = basis @ gm.T * np.exp(-(_distances(at, self.vertices[mk]) / self.taper) ** 2)
        return cross @ s[:m] + s[m] + at @ s[m + 1:]
