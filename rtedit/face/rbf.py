"""The marker-to-mesh map: marker displacements move every vertex (the paper's 7.1).

With the rest mesh ``V0`` and the rest markers ``X0`` fixed, a radial basis
function map from marker displacements to vertex displacements is linear::

    V(t) = V0 + W (X(t) - X0)          W: (n_vertices, n_markers), computed once

Every map here has an affine term, so that ``W`` is exact at the markers
(``W[markers] = I``), reproduces any affine motion of the markers (rigid head
motion included) exactly, and gives the rest mesh for the rest markers.
Markers are vertices of the mesh (:func:`snap_markers` puts markers that sit
on none onto one).

Two maps:

- :func:`euclidean_rbf_weights`, the baseline: the linear kernel ``|x - c|``
  with a degree-1 polynomial (scipy's ``RBFInterpolator(kernel='linear',
  degree=1)``). Its distances go straight through the mouth and eye openings,
  so a lower-lip marker pulls the upper lip (the lips look glued together
  under a jaw opening) and an upper-lid marker drags the lower lid.
- :func:`opening_aware_weights`: near each opening (mouth, eyes: the holes of
  the mesh), a Gaussian-process (kriging) interpolation whose covariance lives
  on the mesh surface, where the opening is a cut: the covariance is the
  Matérn field of the SPDE ``(kappa^2 - Laplacian) u = noise`` discretised
  with the cotangent Laplacian, ``K = A^-1 M A^-1``, ``A = L + kappa^2 M``
  (Lindgren, Rue and Lindström 2011), with the affine drift estimated with it
  (universal kriging: the same block system as an RBF with an affine term,
  so exactness and affine reproduction hold). A point above the mouth is
  correlated with a point below it only through the mouth corners, so the
  two sides move apart and blend smoothly round the corners. Away from the
  openings the baseline is kept (it is the better interpolant on the open
  skin, the nostrils and folds, and beyond the markers), joined by a partition
  of unity: ``W = b W_surface + (1 - b) W_euclidean`` with ``b = 1`` within
  ``inner * width`` of an opening (surface distance to its rim, ``width`` the
  opening's corner-to-corner size) falling smoothly to ``0`` at
  ``outer * width``. Both maps are exact and affine-exact, so the blend is.
  With ``prior`` (:class:`rtedit.face.shape_prior.ShapePrior`, a mesh's own
  expression shapes: the built-in face's), the map predicts from the shapes
  what they can make and interpolates only what they leave at the markers.

The mesh-only work (cotangent Laplacian, openings, distances to them, the
sparse factorisation) is done once per mesh in :class:`SurfaceModel` and
reused for any marker set.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtedit.errors import MotionError

# Partition of unity and covariance, in units of the widest opening's width (the mouth's on a face),
# so that they hold for a mesh in any unit. Chosen by measurement (benchmarks/bench_face_rbf.py).
INNER = 0.6            # surface map alone within INNER * width of an opening's rim
OUTER = 1.2            # baseline alone beyond OUTER * width
CORRELATION = 0.8      # Matérn range 1/kappa, times the widest opening's width
MARGIN = 0.6           # the surface covariance is computed out to (OUTER + MARGIN) widths
OUTER_LOOP_RATIO = 2.5  # a boundary loop this much longer than every other is the mesh's outer rim


# --------------------------------------------------------------------------- meshes

def triangulate(faces) -> np.ndarray:
    """Triangles (T, 3) of a face list: an (F, 3) or (F, 4) array, or polygons of any size (fans).

    Triangles with a repeated vertex (a quad written with one corner twice) are dropped.
    """
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        polys = faces.astype(np.int64)
        if polys.shape[1] == 3:
            tris = polys
        else:
            tris = np.concatenate([polys[:, [0, k, k + 1]] for k in range(1, polys.shape[1] - 1)])
    else:
        out = []
        for f in faces:
            f = [int(i) for i in f]
            out += [(f[0], f[k], f[k + 1]) for k in range(1, len(f) - 1)]
        tris = np.array(out, dtype=np.int64).reshape(-1, 3)
    keep = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
    return tris[keep]


def boundary_loops(triangles: np.ndarray) -> list:
    """The mesh's boundary as closed loops of vertex indices, each in walking order.

    A boundary edge belongs to one triangle only. Two holes that touch at a
    vertex (a pinch) may come out as one loop.
    """
    e = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    n = int(e.max()) + 1 if e.size else 1
    uniq, count = np.unique(e[:, 0] * n + e[:, 1], return_counts=True)
    once = uniq[count == 1]
    edges = np.stack([once // n, once % n], axis=1)
    neighbours: dict = {}
    for a, b in edges:
        neighbours.setdefault(int(a), []).append(int(b))
        neighbours.setdefault(int(b), []).append(int(a))
    used = set()
    loops = []
    for a, b in edges:
        a, b = int(a), int(b)
        if (min(a, b), max(a, b)) in used:
            continue
        loop, cur = [a], b
        used.add((min(a, b), max(a, b)))
        while cur != a:
            loop.append(cur)
            nxt = [n for n in neighbours[cur] if (min(cur, n), max(cur, n)) not in used]
            if not nxt:
                break
            n = nxt[0]
            used.add((min(cur, n), max(cur, n)))
            cur = n
        loops.append(np.array(loop, dtype=np.int64))
    return loops


def _loop_length(vertices, loop) -> float:
    p = vertices[loop]
    return float(np.linalg.norm(p - np.roll(p, -1, axis=0), axis=1).sum())


def find_openings(vertices: np.ndarray, triangles: np.ndarray) -> list:
    """The mesh's holes (mouth, eyes) as boundary loops: every loop except the outer rim.

    The outer rim (the neck's edge, a face mask's border) is the longest loop
    when it is at least :data:`OUTER_LOOP_RATIO` times longer than every other;
    a mesh without one (a closed head cut open only at mouth and eyes) keeps
    all its loops.
    """
    loops = [l for l in boundary_loops(triangles) if len(l) >= 3]
    if len(loops) < 2:
        return []  # no boundary, or a single loop: taken for the outer rim
    lengths = np.array([_loop_length(vertices, l) for l in loops])
    order = np.argsort(-lengths)
    if lengths[order[0]] >= OUTER_LOOP_RATIO * lengths[order[1]]:
        return [loops[i] for i in order[1:]]
    return [loops[i] for i in order]


def opening_width(vertices: np.ndarray, loop: np.ndarray) -> float:
    """Corner-to-corner size of an opening: the largest distance between two of its rim vertices."""
    p = vertices[loop]
    d = np.linalg.norm(p[:, None] - p[None], axis=2)
    return float(d.max())


def cotangent_laplacian(vertices: np.ndarray, triangles: np.ndarray):
    """The cotangent Laplacian (stiffness, positive semi-definite) and the lumped mass (a third of
    each triangle's area per corner), as (scipy.sparse.csc_matrix, ndarray)."""
    import scipy.sparse as sp
    n = len(vertices)
    rows, cols, vals = [], [], []
    area2 = np.linalg.norm(np.cross(vertices[triangles[:, 1]] - vertices[triangles[:, 0]],
                                    vertices[triangles[:, 2]] - vertices[triangles[:, 0]]), axis=1)
    floor = 1e-12 * max(float(np.median(area2)), 1e-300)
    for a, b, c in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        u = vertices[triangles[:, b]] - vertices[triangles[:, a]]
        v = vertices[triangles[:, c]] - vertices[triangles[:, a]]
        cot = np.einsum("ij,ij->i", u, v) / np.maximum(area2, floor)
        rows.append(triangles[:, b])
        cols.append(triangles[:, c])
        vals.append(0.5 * cot)
    off = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    off = (off + off.T).tocsr()
    lap = sp.diags(np.asarray(off.sum(axis=1)).ravel()) - off
    mass = np.bincount(triangles.ravel(), np.repeat(area2 / 6.0, 3), minlength=n)
    mass = np.where(mass > 0, mass, max(float(mass[mass > 0].min()) if (mass > 0).any() else 1.0, 1e-300))
    return lap.tocsc(), mass


def edge_graph(vertices: np.ndarray, triangles: np.ndarray):
    """The mesh's edges as a symmetric sparse graph weighted by edge length."""
    import scipy.sparse as sp
    e = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    length = np.linalg.norm(vertices[e[:, 0]] - vertices[e[:, 1]], axis=1)
    g = sp.coo_matrix((length, (e[:, 0], e[:, 1])), shape=(len(vertices),) * 2).tocsr()
    return g.maximum(g.T)


def _smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


# --------------------------------------------------------------------------- the surface model

class SurfaceModel:
    """What the opening-aware map needs of a mesh, computed once: openings, the blend, the factorisation.

    The surface covariance is computed on the part of the mesh within
    ``(outer + MARGIN)`` widths of an opening (the rest never uses it), which
    halves the work on a whole head.

    Parameters
    ----------
    vertices : ndarray of shape (n_vertices, 3)
        The rest mesh.
    faces : ndarray of shape (n_faces, 3 or 4), or a list of polygons
    openings : list of index arrays, or None
        Rim loops of the openings; default :func:`find_openings`.
    inner, outer : float
        The partition of unity, in opening widths (see the module text).
    correlation : float
        Matérn range in widths of the widest opening.
    """

    def __init__(self, vertices, faces, openings=None, *, inner: float = INNER, outer: float = OUTER,
                 correlation: float = CORRELATION):
        import scipy.sparse as sp
        import scipy.sparse.linalg as spl
        from scipy.sparse.csgraph import dijkstra
        v = np.asarray(vertices, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != 3 or not np.isfinite(v).all():
            raise MotionError(f"vertices must be finite with shape (n, 3), got {v.shape}")
        if not 0 <= inner < outer:
            raise MotionError(f"the blend needs 0 <= inner < outer, got {inner} and {outer}")
        self.vertices = v
        self.triangles = triangulate(faces)
        if self.triangles.size and (self.triangles.min() < 0 or self.triangles.max() >= len(v)):
            raise MotionError(f"faces name vertices outside 0..{len(v) - 1}")
        self.openings = find_openings(v, self.triangles) if openings is None else \
            [np.asarray(o, dtype=np.int64) for o in openings]
        self.widths = [opening_width(v, o) for o in self.openings]
        self.blend = np.zeros(len(v))
        self.domain = np.zeros(0, dtype=np.int64)
        self._local = np.full(len(v), -1, dtype=np.int64)
        self._lu = None
        if not self.openings:
            return
        graph = edge_graph(v, self.triangles)
        near = np.full(len(v), np.inf)  # surface distance to the nearest rim, in that opening's widths
        for loop, width in zip(self.openings, self.widths):
            dist = dijkstra(graph, indices=loop, min_only=True)
            self.blend = np.maximum(self.blend, 1.0 - _smoothstep((dist - inner * width) / ((outer - inner) * width)))
            near = np.minimum(near, dist / width)
        self.domain = np.flatnonzero(near < outer + MARGIN)
        self._local[self.domain] = np.arange(len(self.domain))
        tri = self._local[self.triangles]
        tri = tri[(tri >= 0).all(axis=1)]
        lap, self._mass = cotangent_laplacian(v[self.domain], tri)
        kappa = 1.0 / (correlation * max(self.widths))
        a = (lap + kappa ** 2 * sp.diags(self._mass)).tocsc()
        # Single precision: the solves take half the time, and K's relative error (about 1e-5) moves no
        # guarantee (W is exact at the markers and for affine motion for any symmetric K) nor any figure.
        scale = float(np.abs(a.diagonal()).mean())
        self._lu = spl.splu((a / scale).astype(np.float32), permc_spec="MMD_AT_PLUS_A",
                            options={"SymmetricMode": True})
        self._mass32 = (self._mass / float(self._mass.mean())).astype(np.float32)

    @property
    def surface_vertices(self) -> np.ndarray:
        """Vertices where the surface map has any share (blend > 0)."""
        return np.flatnonzero(self.blend > 0)

    def covariance_columns(self, idx: np.ndarray) -> np.ndarray:
        """Columns ``K[domain, idx]`` of the surface covariance ``A^-1 M A^-1`` (up to a constant factor,
        which kriging ignores) for vertices ``idx`` of the domain (two sparse solves in single
        precision); rows follow :attr:`domain`."""
        local = self._local[np.asarray(idx)]
        if (local < 0).any():
            raise MotionError("covariance_columns: a vertex outside the surface model's domain")
        e = np.zeros((len(self.domain), len(local)), dtype=np.float32)
        e[local, np.arange(len(local))] = 1.0
        return self._lu.solve(self._mass32[:, None] * self._lu.solve(e)).astype(np.float64)


# --------------------------------------------------------------------------- maps

def _check_markers(n_vertices: int, marker_vertices) -> np.ndarray:
    mk = np.asarray(marker_vertices)
    if mk.ndim != 1 or not np.issubdtype(mk.dtype, np.integer):
        raise MotionError("marker_vertices must be a 1-D array of vertex indices")
    mk = mk.astype(np.int64)
    if len(mk) < 4:
        raise MotionError(f"an affine map needs at least 4 markers, got {len(mk)}")
    if mk.min() < 0 or mk.max() >= n_vertices:
        raise MotionError(f"marker vertex indices must be in 0..{n_vertices - 1}")
    uniq, first, count = np.unique(mk, return_index=True, return_counts=True)
    if (count > 1).any():
        v = uniq[count > 1][0]
        both = np.flatnonzero(mk == v)[:2]
        raise MotionError(f"markers {both[0]} and {both[1]} sit on the same vertex {v}: a map through both "
                          "cannot be exact at each")
    return mk


def _affine_system(kernel_cc: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """Solve ``[[K, P], [P^T, 0]] S = [I; 0]`` for S, shape (m + 4, m)."""
    m = len(centers)
    p = np.hstack([np.ones((m, 1)), centers])
    if np.linalg.matrix_rank(p - np.r_[[0.0], centers.mean(0)][None], tol=1e-9 * max(np.ptp(centers), 1e-300)) < 4:
        raise MotionError("the markers lie in a plane (or on a line): an affine map through them is not "
                          "determined; use markers that span the face in depth too")
    a = np.zeros((m + 4, m + 4))
    a[:m, :m] = kernel_cc
    a[:m, m:] = p
    a[m:, :m] = p.T
    rhs = np.zeros((m + 4, m))
    rhs[:m] = np.eye(m)
    try:
        return np.linalg.solve(a, rhs)
    except np.linalg.LinAlgError:
        raise MotionError("the interpolation system of these markers is singular (markers on top of each "
                          "other?)") from None


def _distances(points: np.ndarray, centers: np.ndarray) -> np.ndarray:
    d2 = (points ** 2).sum(1)[:, None] + (centers ** 2).sum(1)[None] - 2.0 * points @ centers.T
    return np.sqrt(np.maximum(d2, 0.0))


def euclidean_rbf_weights(centers, points) -> np.ndarray:
    """The baseline map: linear-kernel RBF with a degree-1 polynomial, as a matrix.

    Parameters
    ----------
    centers : ndarray of shape (n_markers, 3)
        Rest marker positions.
    points : ndarray of shape (n_points, 3)
        Where to evaluate (the rest mesh's vertices).

    Returns
    -------
    W : ndarray of shape (n_points, n_markers)
        ``f(points) = W f(centers)`` for any values at the markers, the
        interpolant of scipy's ``RBFInterpolator(centers, values,
        kernel='linear', degree=1)``.
    """
    c = np.asarray(centers, dtype=np.float64)
    x = np.asarray(points, dtype=np.float64)
    s = _affine_system(-_distances(c, c), c)
    m = len(c)
    out = -_distances(x, c) @ s[:m]
    out += s[m] + x @ s[m + 1:]
    return out


def surface_kriging_weights(model: SurfaceModel, marker_vertices, rows=None) -> np.ndarray:
    """The surface map alone: universal kriging with the surface covariance and an affine drift.

    Markers outside the model's domain take no part (their columns are zero);
    the drift is fitted on the others, so affine motion is still exact.

    Returns ``W`` of shape (len(rows), n_markers) for the vertices ``rows``
    (default: those where the blend is above zero), all inside the domain.
    """
    if model._lu is None:
        raise MotionError("the mesh has no openings, so there is no surface map to build (use the baseline)")
    mk = _check_markers(len(model.vertices), marker_vertices)
    rows = model.surface_vertices if rows is None else np.asarray(rows, dtype=np.int64)
    if (model._local[rows] < 0).any():
        raise MotionError("surface_kriging_weights: rows outside the surface model's domain")
    inside = np.flatnonzero(model._local[mk] >= 0)
    if len(inside) < 4:
        raise MotionError(f"only {len(inside)} markers lie near the mouth and eyes: the surface map needs 4 or more")
    k = model.covariance_columns(mk[inside])
    kcc = k[model._local[mk[inside]]]
    s = _affine_system(0.5 * (kcc + kcc.T), model.vertices[mk[inside]])
    m = len(inside)
    out = np.zeros((len(rows), len(mk)))
    out[:, inside] = k[model._local[rows]] @ s[:m] + s[m] + model.vertices[rows] @ s[m + 1:]
    return out


def opening_aware_weights(vertices, faces, marker_vertices, *, model: SurfaceModel | None = None,
                          openings=None, prior=None) -> np.ndarray:
    """The opening-aware map ``W`` (n_vertices, n_markers); see the module text.

    Parameters
    ----------
    vertices : ndarray of shape (n_vertices, 3)
    faces : ndarray of shape (n_faces, 3 or 4), or a list of polygons
    marker_vertices : ndarray of int, shape (n_markers,)
        The vertex each marker sits on.
    model : SurfaceModel, optional
        The mesh's precomputed model (built here when absent).
    openings : list of index arrays, optional
        Rim loops of the openings, when :func:`find_openings` would get them wrong.
    prior : rtedit.face.shape_prior.ShapePrior, optional
        The mesh's expression shapes: the map then predicts what they can make
        and interpolates what is left (see :mod:`rtedit.face.shape_prior`).
    """
    v = np.asarray(vertices, dtype=np.float64)
    mk = _check_markers(len(v), marker_vertices)
    if model is None:
        model = SurfaceModel(v, faces, openings)
    w = euclidean_rbf_weights(v[mk], v)
    rows = model.surface_vertices
    if len(rows):
        b = model.blend[rows][:, None]
        w[rows] = b * surface_kriging_weights(model, mk, rows) + (1.0 - b) * w[rows]
    w[mk] = np.eye(len(mk))  # exact to the last bit (it is already, to round-off)
    if prior is not None:
        rows = np.flatnonzero(prior.blend > 0)
        at = np.union1d(rows, mk)
        shaped = prior.weights(mk, at)
        # W_open interpolates what W_shapes leaves at the markers: exact there and for affine motion still.
        w[rows] += prior.blend[rows, None] * (shaped[np.searchsorted(at, rows)]
                                              - w[rows] @ shaped[np.searchsorted(at, mk)])
        w[mk] = np.eye(len(mk))
    return w


# --------------------------------------------------------------------------- the map as an object

@dataclass(frozen=True, eq=False)
class MarkerMap:
    """``V(t) = V0 + W (X(t) - X0)`` for a fixed rest mesh and rest markers.

    Parameters
    ----------
    weights : ndarray of shape (n_vertices, n_markers)
    rest_vertices : ndarray of shape (n_vertices, 3)
    marker_vertices : ndarray of shape (n_markers,)
    """

    weights: np.ndarray
    rest_vertices: np.ndarray
    marker_vertices: np.ndarray

    def __post_init__(self):
        w = np.ascontiguousarray(self.weights, dtype=np.float64)
        v = np.ascontiguousarray(self.rest_vertices, dtype=np.float64)
        mk = np.asarray(self.marker_vertices, dtype=np.int64)
        if w.shape != (len(v), len(mk)):
            raise MotionError(f"weights must have shape ({len(v)}, {len(mk)}), got {w.shape}")
        for a in (w, v, mk):
            a.setflags(write=False)
        object.__setattr__(self, "weights", w)
        object.__setattr__(self, "rest_vertices", v)
        object.__setattr__(self, "marker_vertices", mk)

    @property
    def rest_markers(self) -> np.ndarray:
        return self.rest_vertices[self.marker_vertices]

    def apply(self, markers) -> np.ndarray:
        """Vertices for marker positions (..., n_markers, 3) -> (..., n_vertices, 3)."""
        x = np.asarray(markers, dtype=np.float64)
        m = len(self.marker_vertices)
        if x.shape[-2:] != (m, 3):
            raise MotionError(f"markers must have shape (..., {m}, 3), got {x.shape}")
        if not np.isfinite(x).all():
            raise MotionError("marker positions must be finite (fill the gaps first)")
        d = x - self.rest_markers
        lead = d.shape[:-2]
        flat = np.moveaxis(d.reshape((-1, m, 3)), 0, 1).reshape(m, -1)  # (m, frames*3)
        out = (self.weights @ flat).reshape(len(self.rest_vertices), -1, 3)
        return (np.moveaxis(out, 1, 0) + self.rest_vertices).reshape(lead + self.rest_vertices.shape)


# --------------------------------------------------------------------------- snapping

@dataclass(frozen=True)
class Snap:
    """Markers put on a mesh: the vertex of each, the similarity that aligned them, how far each was."""

    vertices: np.ndarray     # (n_markers,) vertex index of each marker
    scale: float
    rotation: np.ndarray     # (3, 3), applied as x @ rotation.T
    translation: np.ndarray  # (3,)
    distances: np.ndarray    # (n_markers,) aligned marker to its vertex, in the mesh's unit

    def transform(self, points) -> np.ndarray:
        """Points in the markers' frame -> the mesh's frame."""
        return self.scale * np.asarray(points, dtype=np.float64) @ self.rotation.T + self.translation


def similarity_procrustes(source: np.ndarray, target: np.ndarray, weights=None, *, scaling: bool = True):
    """Scale s, rotation R, translation t minimising sum w |s R source + t - target|^2 (Umeyama)."""
    w = np.ones(len(source)) if weights is None else np.asarray(weights, dtype=np.float64)
    w = w / w.sum()
    ms, mt = w @ source, w @ target
    a, b = source - ms, target - mt
    cov = (b * w[:, None]).T @ a
    u, sig, vt = np.linalg.svd(cov)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    e = np.diag([1.0, 1.0, d])
    r = u @ e @ vt
    var = float(w @ (a ** 2).sum(1))
    s = float(np.trace(np.diag(sig) @ e) / var) if scaling and var > 0 else 1.0
    return s, r, mt - s * r @ ms


def snap_markers(rest_markers, vertices, *, anchors=None, scale: float = 1.0, normals=None, candidates=None,
                 unique: bool = True) -> Snap:
    """Put markers that sit on no vertex onto the mesh: align the rest markers, then snap each to a vertex.

    The alignment is a similarity (scale, rotation, translation):

    - with ``anchors`` (marker index -> vertex index for three or more
      markers: named landmarks, a partial marker map), the Procrustes fit of
      those markers onto their vertices (with scale);
    - without, the markers are taken to be in the mesh's frame already and
      ``scale`` converts their unit (0.1 for mm on a mesh in cm).

    Each aligned marker then goes to the vertex nearest to it or, with
    ``normals``, among its 16 nearest vertices to the one whose normal line
    passes nearest (a marker sits on the skin a marker's radius out along
    the normal, and in a dense fold the nearest vertex is not its foot).
    ``unique``: never two on one vertex, the farther taking its next best.

    Parameters
    ----------
    rest_markers : ndarray of shape (n_markers, 3)
    vertices : ndarray of shape (n_vertices, 3)
    anchors : dict of int to int, optional
    scale : float
        Marker unit -> mesh unit, used without anchors.
    normals : ndarray of shape (n_vertices, 3), optional
        Unit vertex normals.
    candidates : index array, optional
        Vertices markers may go to (default all; for a face, its skin).
    """
    from scipy.spatial import cKDTree
    x = np.asarray(rest_markers, dtype=np.float64)
    v = np.asarray(vertices, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 3 or len(x) < 1 or not np.isfinite(x).all():
        raise MotionError(f"rest markers must be finite with shape (n, 3), got {x.shape}")
    if not (np.isfinite(scale) and scale > 0):
        raise MotionError(f"scale must be positive, got {scale}")
    pool = np.arange(len(v)) if candidates is None else np.asarray(candidates, dtype=np.int64)
    if anchors:
        keys = np.array([int(k) for k in anchors], dtype=np.int64)
        vals = np.array([int(anchors[k]) for k in anchors], dtype=np.int64)
        if len(keys) < 3:
            raise MotionError(f"an alignment needs 3 or more anchors, got {len(keys)}")
        if keys.min() < 0 or keys.max() >= len(x) or vals.min() < 0 or vals.max() >= len(v):
            raise MotionError("anchors must map marker indices to vertex indices of the mesh")
        s, r, t = similarity_procrustes(x[keys], v[vals])
    else:
        s, r, t = float(scale), np.eye(3), np.zeros(3)
    y = s * x @ r.T + t
    k = min(16, len(pool))
    d, idx = cKDTree(v[pool]).query(y, k=k)
    d, idx = d.reshape(len(x), k), idx.reshape(len(x), k)
    cost = d
    if normals is not None:
        nrm = np.asarray(normals, dtype=np.float64)[pool][idx]           # (m, k, 3)
        off = y[:, None, :] - v[pool][idx]
        along = np.einsum("mkc,mkc->mk", off, nrm)
        cost = np.linalg.norm(off - along[..., None] * nrm, axis=2) + 1e-3 * d
    order = np.argsort(cost, axis=1)
    idx, d, cost = (np.take_along_axis(a, order, axis=1) for a in (idx, d, cost))
    chosen, dist = idx[:, 0].copy(), d[:, 0].copy()
    if unique:
        taken = set()
        for i in np.argsort(cost[:, 0]):
            for j in range(k):
                if idx[i, j] not in taken:
                    taken.add(idx[i, j])
                    chosen[i], dist[i] = idx[i, j], d[i, j]
                    break
            else:
                raise MotionError(f"marker {i} has no free vertex among its {k} nearest: the mesh is too coarse "
                                  "for this many markers")
    return Snap(pool[chosen], float(s), r, t, dist)
