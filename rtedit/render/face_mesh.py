"""The drawn face (numpy only): a rig's mesh closed at its openings, and the components mapped onto it.

Because a face model's markers are ``X(t) = E{x} + P A u(t)`` and the rig's
marker-to-mesh map is linear (``V = V0 + W (X - X0)``, :mod:`rtedit.face.rbf`),
the mesh is linear in the components too:
``V(t) = C + sum_i u_i(t) G_i`` with ``C = V0 + W (E{x} - X0)`` and
``G_i = W (P A)_i`` (:func:`face_basis`). The head's rigid motion, taken
off before the decomposition, is put back per frame as one transform.

A rig's mesh has holes (the ICT face's mouth and eyes, its neck). So that
no view shows through the head, :func:`face_geometry` adds parts, each
made of *extra* vertices that are fixed linear combinations of the rig's
(``extra = A V + b``): whatever moves the rig's vertices moves them, and
the components' bases extend the same way (``A G_i``), so they cost the
GPU nothing more than the skin does:

- a mouth cavity: a closed pocket behind the mouth's rim, each ring a
  shrinking copy of the rim set back along the face's forward direction,
  so it opens and closes with the lips (dark, darker inside);
- teeth: an upper and a lower row inside the cavity behind the lips, each
  a closed bar along an arc that follows the rim's curve; the upper fixed
  in the head's frame, the lower moving with the lower lip's rim (its mean
  plus a fixed offset), so it drops with the jaw;
- eyeballs: spheres behind each eye opening, fixed in the head's frame
  (``A = 0``), so they follow the head and not the eyelids, each in a
  dark socket from the rim (which moves with the lids) to behind it;
- caps: the mesh's other boundary loops (the ICT head's neck, a face
  mask's outline) closed with a fan.

Each part's vertices are its own (rim vertices are copied), so a part's
normals do not bend the skin's; every part is wound as the skin is, so the
built-in head comes out closed with every triangle facing outwards, and
its back faces can be culled (:attr:`FaceGeometry.closed`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy import sparse

from rtedit.errors import MotionError
from rtedit.face import rbf

FLAT = np.cos(np.radians(25.0))  # coarsened: the most a taken vertex's normal may turn from its taker's

SKIN, CAVITY, EYE, CAP, TEETH = 0, 1, 2, 3, 4  # materials, as face.frag reads them
CAVITY_RINGS = ((0.06, 0.10), (0.22, 0.30), (0.50, 0.48), (0.80, 0.58))  # (shrink to the centre, depth / width)
CAVITY_DEPTH = 0.62   # the pocket's bottom, times the mouth's width
EYE_RADIUS = 0.5      # the sphere fitted through an eye's rim, times the opening's width
EYE_SHRINK = 0.85     # the eyeball's radius, times the rim's nearest distance from its centre
SOCKET_CLEARANCE = 1.1  # the socket's ring beside the eyeball, times its radius from the centre
SOCKET_DEPTH = 1.5    # the socket's bottom behind the eyeball's centre, times its radius
EYE_SEGMENTS = (24, 14)  # around, front to back
# A row of teeth, times the mouth's width: behind the rim's front, high, thick, across; the lower row is
# set back by half a thickness behind the upper (the upper's edge overlaps it by TEETH_OVERLAP).
TEETH_SETBACK, TEETH_HEIGHT, TEETH_THICKNESS, TEETH_SPAN = 0.13, 0.21, 0.10, 0.80
TEETH_OVERLAP = 0.02
TEETH_WIDTH = 0.17   # one tooth along the row (face.frag draws a line between two)
TEETH_SEGMENTS = 25  # along each row (odd: one section in the middle)


@dataclass(frozen=True, eq=False)
class FaceGeometry:
    """A rig's mesh with the parts that close it.

    Attributes
    ----------
    n_rig : int
        The rig's vertices come first; the parts' extra vertices follow.
    triangles : ndarray of int32, shape (n_triangles, 3)
        Counter-clockwise seen from outside.
    material : ndarray of int32, shape (n_vertices,)
        :data:`SKIN`, :data:`CAVITY`, :data:`EYE`, :data:`CAP` or :data:`TEETH`.
    aux : ndarray of float32, shape (n_vertices, 3)
        Per-material data: an eye vertex's direction from its eyeball's
        centre (rest frame); a cavity vertex's depth share (0 at the rim, 1
        at the bottom) in x; a tooth vertex's share of the way to the row's
        ends, its place in teeth along the row, and its row (0 upper, 1 lower).
    extra : scipy.sparse.csr_matrix, shape (n_extra, n_rig)
        ``A``: each extra vertex is ``A V + b``.
    offset : ndarray of shape (n_extra, 3)
        ``b``, in the head's frame.
    marker_vertices : ndarray of int, shape (n_markers,)
    forward : ndarray of shape (3,)
        The way the face looks, in the rest frame (the eyes' irises face it).
    size : float
        The rest mesh's largest extent.
    incident_offsets : ndarray of int32, shape (n_vertices + 1,)
    incident : ndarray of int32, shape (3 * n_triangles, 2)
        Each vertex's triangles (CSR: rows ``incident_offsets[v]`` to
        ``incident_offsets[v + 1]``), each as its two other corners in
        winding order, so that ``cross(p[b] - p[v], p[c] - p[v])`` is the
        triangle's area-weighted normal (the normal pass reads two
        positions a triangle, not three and the triangle).
    ranges : tuple of (material, first triangle, count)
        The triangles are sorted by material; each is drawn on its own.
    coarse : ndarray of int32, shape (n_coarse, 3)
        A coarser level of the same surface over the same vertices (about a
        quarter of the triangles, :func:`coarsened`), for small views: it is
        drawn from the same deformed vertices and normals.
    coarse_ranges : tuple of (material, first triangle, count)
        As :attr:`ranges`, for :attr:`coarse`.
    closed : bool
        The whole is a closed surface wound outwards (each edge shared by two
        triangles walking it in opposite ways, copies of a vertex taken as
        one; positive volume): back faces may be culled.
    """

    n_rig: int
    triangles: np.ndarray
    material: np.ndarray
    aux: np.ndarray
    extra: sparse.csr_matrix
    offset: np.ndarray
    marker_vertices: np.ndarray
    forward: np.ndarray
    size: float
    incident_offsets: np.ndarray
    incident: np.ndarray
    ranges: tuple = ()
    closed: bool = False
    coarse: np.ndarray | None = None
    coarse_ranges: tuple = ()

    @property
    def n_vertices(self) -> int:
        return self.n_rig + self.extra.shape[0]

    def extend(self, vertices: np.ndarray) -> np.ndarray:
        """Rig vertices (..., n_rig, 3) with the parts' vertices after them: (..., n_vertices, 3)."""
        v = np.asarray(vertices, dtype=np.float64)
        if v.shape[-2:] != (self.n_rig, 3):
            raise MotionError(f"vertices must end in ({self.n_rig}, 3), got {v.shape}")
        lead = v.shape[:-2]
        flat = np.moveaxis(v.reshape((-1, self.n_rig, 3)), 0, 1).reshape(self.n_rig, -1)
        extra = (self.extra @ flat).reshape(-1, flat.shape[1] // 3, 3)
        extra = np.moveaxis(extra, 1, 0) + self.offset
        return np.concatenate([v.reshape((-1, self.n_rig, 3)), extra], axis=1).reshape(lead + (self.n_vertices, 3))

    def extend_basis(self, basis: np.ndarray) -> np.ndarray:
        """Per-vertex bases (n_rig, 3, k) of the rig with the parts' (no offset): (n_vertices, 3, k)."""
        g = np.asarray(basis, dtype=np.float64)
        if g.ndim != 3 or g.shape[:2] != (self.n_rig, 3):
            raise MotionError(f"bases must have shape ({self.n_rig}, 3, k), got {g.shape}")
        extra = (self.extra @ g.reshape(self.n_rig, -1)).reshape(-1, 3, g.shape[2])
        return np.concatenate([g, extra])

    def aligned(self, rotation: np.ndarray, translation: np.ndarray) -> FaceGeometry:
        """The parts placed for a head frame that is the rest frame moved by ``p -> R p + t``.

        The rig's vertices come from the markers, already in that frame; the
        offsets of the parts follow them: an extra vertex whose row of ``A``
        sums to ``s`` has ``1 - s`` of its offset a point (fixed in the head's
        frame), the rest a direction. ``aux`` and ``forward`` stay in the
        rest frame, where the shader compares them.
        """
        r = np.asarray(rotation, dtype=np.float64)
        t = np.asarray(translation, dtype=np.float64)
        fixed = 1.0 - np.asarray(self.extra.sum(axis=1)).reshape(-1)  # the share of each offset that is a point
        return replace(self, offset=self.offset @ r.T + fixed[:, None] * t)

    def normals(self, vertices: np.ndarray) -> np.ndarray:
        """Area-weighted unit vertex normals of the whole geometry (n_vertices, 3), as the GPU computes them."""
        v = np.asarray(vertices, dtype=np.float64)
        t = self.triangles
        n = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
        out = np.zeros_like(v)
        for k in range(3):
            np.add.at(out, t[:, k], n)
        length = np.linalg.norm(out, axis=1, keepdims=True)
        return np.where(length > 0, out / np.where(length > 0, length, 1.0), np.array([0.0, 0.0, 1.0]))


def classify_openings(vertices: np.ndarray, openings: list) -> tuple:
    """(mouth loop or None, [eye loops]) of a face's openings, Y up.

    The mouth is the lowest opening, when it lies below the others by more
    than its own height (or is the only one); the rest are eyes.
    """
    loops = [np.asarray(o, dtype=np.int64) for o in openings if len(o) >= 3]
    if not loops:
        return None, []
    heights = np.array([vertices[o, 1].mean() for o in loops])
    low = int(np.argmin(heights))
    others = [o for i, o in enumerate(loops) if i != low]
    span = float(np.ptp(vertices[loops[low], 1]))
    if not others or all(heights[low] + span < vertices[o, 1].mean() for o in others):
        return loops[low], others
    return None, loops


def _directed_edges(triangles: np.ndarray) -> set:
    t = triangles
    return set(zip(t[:, 0].tolist(), t[:, 1].tolist())) | set(zip(t[:, 1].tolist(), t[:, 2].tolist())) | \
        set(zip(t[:, 2].tolist(), t[:, 0].tolist()))


def _as_skin_walks(loop: np.ndarray, edges: set) -> np.ndarray:
    """The loop in the order the skin's triangles walk its edges (so that a part wound against it is consistent)."""
    forward = sum((int(a), int(b)) in edges for a, b in zip(loop, np.roll(loop, -1)))
    return loop if 2 * forward >= len(loop) else loop[::-1]


class _Builder:
    """Extra vertices (rows of A, offsets, materials, aux) and triangles, collected part by part."""

    def __init__(self, n_rig: int):
        self.n_rig = n_rig
        self.rows, self.cols, self.vals = [], [], []
        self.offset, self.material, self.aux = [], [], []
        self.triangles = []

    def vertex(self, weights: dict, offset, material: int, aux=(0.0, 0.0, 0.0)) -> int:
        row = len(self.offset)
        for col, w in weights.items():
            self.rows.append(row)
            self.cols.append(int(col))
            self.vals.append(float(w))
        self.offset.append(np.asarray(offset, dtype=np.float64))
        self.material.append(material)
        self.aux.append(aux)
        return self.n_rig + row

    def strip(self, outer: list, inner: list) -> None:
        """Triangles between two rings walked the skin's way (outer first), wound against the outer ring's walk."""
        n = len(outer)
        for j in range(n):
            a, b, c, d = outer[j], outer[(j + 1) % n], inner[j], inner[(j + 1) % n]
            self.triangles += [(b, a, c), (b, c, d)]

    def fan(self, ring: list, centre: int) -> None:
        n = len(ring)
        self.triangles += [(ring[(j + 1) % n], ring[j], centre) for j in range(n)]


def _forward(vertices: np.ndarray, loops: list) -> np.ndarray:
    """The way the face looks: from the mesh's box centre to its openings, level (Y up)."""
    centre = (vertices.min(axis=0) + vertices.max(axis=0)) / 2
    target = np.mean([vertices[o].mean(axis=0) for o in loops], axis=0) if loops else vertices.mean(axis=0)
    f = target - centre
    f[1] = 0.0
    n = np.linalg.norm(f)
    return f / n if n > 1e-9 else np.array([0.0, 0.0, 1.0])


def _cavity(b: _Builder, v: np.ndarray, loop: np.ndarray, forward: np.ndarray) -> None:
    n = len(loop)
    width = float(np.ptp(v[loop] @ _side(forward)))
    share = 1.0 / n
    rings = [[b.vertex({int(i): 1.0}, np.zeros(3), CAVITY) for i in loop]]
    for shrink, depth in CAVITY_RINGS:  # each rim vertex drawn towards the rim's centroid, set back
        ring = []
        for i in loop:
            weights = {int(k): shrink * share for k in loop}
            weights[int(i)] += 1.0 - shrink
            ring.append(b.vertex(weights, -depth * width * forward, CAVITY, (depth / CAVITY_DEPTH, 0, 0)))
        rings.append(ring)
    for outer, inner in zip(rings, rings[1:]):
        b.strip(outer, inner)
    bottom = b.vertex({int(k): share for k in loop}, -CAVITY_DEPTH * width * forward, CAVITY, (1.0, 0, 0))
    b.fan(rings[-1], bottom)


def _teeth(b: _Builder, v: np.ndarray, loop: np.ndarray, forward: np.ndarray) -> None:
    """Upper and lower teeth behind the mouth's rim: each row a closed bar along an arc that follows the
    rim's curve back towards its corners. The upper row is fixed in the head's frame; each vertex of the
    lower row is the mean of the lower half of the rim plus a fixed offset, so the row drops with the jaw."""
    side = _side(forward)
    up = np.cross(forward, side)
    rim = v[loop]
    across, depth = rim @ side, rim @ forward
    width = float(np.ptp(across))
    left, right = int(np.argmin(across)), int(np.argmax(across))
    centre = 0.5 * (rim[left] + rim[right])  # the corners' midpoint: where the lips meet, in height
    lower = [int(i) for i, h in zip(loop, rim @ up) if h < centre @ up]
    s = np.linspace(-1.0, 1.0, TEETH_SEGMENTS)[:, None]
    run_back = depth.max() - 0.5 * (depth[left] + depth[right])  # the rim from its front to its corners
    line = (centre + 0.5 * TEETH_SPAN * width * s * side
            + (depth.max() - centre @ forward - run_back * (TEETH_SPAN * s) ** 2 - TEETH_SETBACK * width) * forward)
    thick, tall = TEETH_THICKNESS * width, TEETH_HEIGHT * width
    along = np.cumsum(np.r_[0.0, np.linalg.norm(np.diff(line, axis=0), axis=1)]) / (TEETH_WIDTH * width)
    along -= along[len(along) // 2]  # two teeth meet in the middle
    for row, (top, back) in enumerate(((tall - TEETH_OVERLAP * width, 0.0), (0.0, 1.5 * thick))):
        front = line + top * up - back * forward
        section = np.stack([front, front - tall * up, front - tall * up - thick * forward, front - thick * forward],
                           axis=1)  # (segments, 4, 3): front top, front bottom, back bottom, back top
        aux = [(abs(float(si)), float(ti), float(row)) for si, ti in zip(s[:, 0], along)]
        if row == 0 or not lower:
            ids = [[b.vertex({}, p, TEETH, a) for p in ring] for ring, a in zip(section, aux)]
        else:
            mean, share = v[lower].mean(axis=0), 1.0 / len(lower)
            ids = [[b.vertex({k: share for k in lower}, p - mean, TEETH, a) for p in ring] for ring, a in zip(section, aux)]
        _bar(b, np.array(ids), section)


def _bar(b: _Builder, ids: np.ndarray, points: np.ndarray) -> None:
    """A closed bar through sections ``ids`` (n, 4) at rest positions ``points`` (n, 4, 3), its ends shut,
    each triangle wound outwards (away from its sections' centre; at an end, away from the next section)."""
    centres = points.mean(axis=1)
    pos = {int(i): p for i, p in zip(ids.reshape(-1), points.reshape(-1, 3))}
    tris = []
    for r in range(len(ids) - 1):
        inside = 0.5 * (centres[r] + centres[r + 1])
        for j in range(4):
            k = (j + 1) % 4
            tris += [((ids[r, j], ids[r + 1, j], ids[r + 1, k]), inside), ((ids[r, j], ids[r + 1, k], ids[r, k]), inside)]
    for end, nxt in ((0, 1), (-1, -2)):
        tris += [((ids[end, 0], ids[end, 1], ids[end, 2]), centres[nxt]), ((ids[end, 0], ids[end, 2], ids[end, 3]),
                                                                          centres[nxt])]
    for (a, c, d), inside in tris:
        p0, p1, p2 = pos[int(a)], pos[int(c)], pos[int(d)]
        outwards = np.dot(np.cross(p1 - p0, p2 - p0), (p0 + p1 + p2) / 3 - inside) > 0
        b.triangles.append((int(a), int(c), int(d)) if outwards else (int(a), int(d), int(c)))


def _side(forward: np.ndarray) -> np.ndarray:
    s = np.cross(np.array([0.0, 1.0, 0.0]), forward)
    n = np.linalg.norm(s)
    return s / n if n > 1e-9 else np.array([1.0, 0.0, 0.0])


def eyeball(v: np.ndarray, loop: np.ndarray, forward: np.ndarray) -> tuple:
    """(centre, radius) of the eyeball behind an eye opening, in the rest frame.

    The centre is where a sphere of :data:`EYE_RADIUS` times the opening's
    width best passes through the rim (least squares, started behind the
    rim's centroid); the eyeball is :data:`EYE_SHRINK` of the rim's nearest
    distance from it, so that the lids, closing over it in a blink, stay in
    front of it. The socket (:func:`_eye`) fills the gap at the rim.
    """
    from scipy.optimize import least_squares
    rim = v[loop]
    fit_radius = EYE_RADIUS * float(np.ptp(rim @ _side(forward)))
    start = rim.mean(axis=0) - 0.6 * fit_radius * forward
    centre = least_squares(lambda c: np.linalg.norm(rim - c, axis=1) - fit_radius, start).x
    return centre, EYE_SHRINK * float(np.linalg.norm(rim - centre, axis=1).min())


def _eye(b: _Builder, v: np.ndarray, loop: np.ndarray, forward: np.ndarray) -> None:
    """An eyeball fixed in the head's frame, in a dark socket from the rim to behind it."""
    centre, radius = eyeball(v, loop, forward)
    side = _side(forward)
    up = np.cross(forward, side)
    around, along = EYE_SEGMENTS
    dirs = [forward]
    for i in range(1, along):
        theta = np.pi * i / along
        for j in range(around):
            phi = 2 * np.pi * j / around
            dirs.append(np.cos(theta) * forward + np.sin(theta) * (np.cos(phi) * side + np.sin(phi) * up))
    dirs.append(-forward)
    first = b.n_rig + len(b.offset)
    ids = [b.vertex({}, centre + radius * d, EYE, tuple(float(x) for x in d)) for d in dirs]
    front, back = ids[0], ids[-1]
    ring = lambda i: ids[1 + (i - 1) * around: 1 + i * around]
    tris = [(front, ring(1)[j], ring(1)[(j + 1) % around]) for j in range(around)]
    for i in range(1, along - 1):
        r0, r1 = ring(i), ring(i + 1)
        for j in range(around):
            k = (j + 1) % around
            tris += [(r0[j], r1[j], r1[k]), (r0[j], r1[k], r0[k])]
    tris += [(back, ring(along - 1)[(j + 1) % around], ring(along - 1)[j]) for j in range(around)]
    pos = np.asarray(b.offset)[first - b.n_rig:]
    for t in tris:  # wound outwards, whatever the axes' handedness
        p0, p1, p2 = (pos[i - first] for i in t)
        b.triangles.append(t if np.dot(np.cross(p1 - p0, p2 - p0), (p0 + p1 + p2) / 3 - centre) > 0
                           else (t[0], t[2], t[1]))
    # The socket: the rim, a ring half on the rim and half fixed beside the eyeball's equator, a bottom behind it.
    rim = v[loop]
    deep = rim - (np.dot(rim - centre, forward)[:, None]) * forward  # the rim brought back to the centre's depth
    radial = deep - centre
    deep = centre + radial / np.linalg.norm(radial, axis=1, keepdims=True) * SOCKET_CLEARANCE * radius
    ring0 = [b.vertex({int(i): 1.0}, np.zeros(3), CAVITY) for i in loop]
    ring1 = [b.vertex({int(i): 0.5}, 0.5 * q, CAVITY, (0.6, 0, 0)) for i, q in zip(loop, deep)]
    b.strip(ring0, ring1)
    b.fan(ring1, b.vertex({}, centre - SOCKET_DEPTH * radius * forward, CAVITY, (1.0, 0, 0)))


def _cap(b: _Builder, loop: np.ndarray) -> None:
    share = 1.0 / len(loop)
    ring = [b.vertex({int(i): 1.0}, np.zeros(3), CAP) for i in loop]
    b.fan(ring, b.vertex({int(k): share for k in loop}, np.zeros(3), CAP))


def face_geometry(rig, *, cavity: bool = True, teeth: bool = True, eyes: bool = True,
                  caps: bool = True) -> FaceGeometry:
    """The drawn face of a :class:`~rtedit.face.rig.FaceRig`: its mesh, a mouth cavity with teeth, eyeballs
    and caps.

    The openings are the rig's (:attr:`FaceRig.openings`, or the mesh's
    holes for a Euclidean rig); the mouth is the lowest of them
    (:func:`classify_openings`). The face is taken to look along its
    openings, away from the mesh's centre, level with Y up (the built-in
    face and MediaPipe's look along +Z).
    """
    v = np.asarray(rig.vertices, dtype=np.float64)
    skin = rbf.triangulate(rig.faces)
    openings = rig.openings or rbf.find_openings(v, skin)
    mouth, eye_loops = classify_openings(v, openings)
    edges = _directed_edges(skin)
    forward = _forward(v, [o for o in ([mouth] if mouth is not None else []) + eye_loops])
    b = _Builder(len(v))
    if cavity and mouth is not None:
        _cavity(b, v, _as_skin_walks(mouth, edges), forward)
        if teeth:
            _teeth(b, v, mouth, forward)
    if eyes:
        for loop in eye_loops:
            _eye(b, v, _as_skin_walks(loop, edges), forward)
    if caps:
        known = {frozenset(int(i) for i in o) for o in openings}
        for loop in rbf.boundary_loops(skin):
            if len(loop) >= 3 and frozenset(int(i) for i in loop) not in known:
                _cap(b, _as_skin_walks(loop, edges))
    n_extra = len(b.offset)
    extra = sparse.csr_matrix((b.vals, (b.rows, b.cols)), shape=(n_extra, len(v)))
    offset = np.asarray(b.offset, dtype=np.float64).reshape(-1, 3)
    triangles = np.concatenate([skin, np.asarray(b.triangles, dtype=np.int64).reshape(-1, 3)])
    material = np.concatenate([np.full(len(v), SKIN), np.asarray(b.material, dtype=np.int64)])
    aux = np.concatenate([np.zeros((len(v), 3)), np.asarray(b.aux, dtype=np.float64).reshape(-1, 3)])
    closed, volume = _closed(triangles, extra, offset, v)
    if closed and volume < 0:  # a mesh wound inwards: turn every triangle (the parts were wound as its skin)
        triangles = triangles[:, ::-1]
    triangles, ranges = _by_material(triangles, material)
    n = len(v) + n_extra
    rest = np.concatenate([v, extra @ v + offset])
    coarse, coarse_ranges = _by_material(coarsened(triangles, rest, material != SKIN), material)
    corners = np.argsort(triangles.reshape(-1), kind="stable")
    counts = np.bincount(triangles.reshape(-1), minlength=n)
    return FaceGeometry(len(v), triangles, material.astype(np.int32), aux.astype(np.float32), extra, offset,
                        np.asarray(rig.marker_vertices, dtype=np.int64), forward, float(np.ptp(v, axis=0).max()),
                        np.concatenate([[0], np.cumsum(counts)]).astype(np.int32), _other_corners(triangles, corners),
                        ranges, bool(closed), coarse, coarse_ranges)


def _by_material(triangles: np.ndarray, material: np.ndarray) -> tuple:
    """(triangles sorted by their first vertex's material as int32, ((material, first, count), ...))."""
    order = np.argsort(material[triangles[:, 0]], kind="stable")
    triangles = np.ascontiguousarray(triangles[order]).astype(np.int32)
    kinds, first, count = np.unique(material[triangles[:, 0]], return_index=True, return_counts=True)
    return triangles, tuple((int(k), int(f), int(c)) for k, f, c in zip(kinds, first, count))


def coarsened(triangles: np.ndarray, vertices: np.ndarray, keep=None) -> np.ndarray:
    """A coarser mesh over a subset of the same vertices, (n_coarse, 3), as closed as the mesh.

    Each vertex not yet taken takes its untaken neighbours (one ring along
    the mesh's edges, so no cluster reaches across an opening such as the
    lips); vertices on an edge of one triangle only (a part's rim, where it
    meets the skin through copied vertices) neither take nor are taken, so
    the seams stay shut, and a vertex whose normal at rest turns more than
    :data:`FLAT` from its taker's stays (ears, nostrils). Every triangle moves onto its corners' takers; those that
    collapse are dropped, and of a triangle found twice, one is kept (both
    when they face opposite ways: a fin). A vertex whose move would turn a
    triangle over at rest (``vertices``, (n_vertices, 3)) stays, and so do
    the vertices ``keep`` (a mask (n_vertices,): the parts, small already).
    """
    t = np.asarray(triangles, dtype=np.int64)
    v = np.asarray(vertices, dtype=np.float64)
    n = len(v)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    sym = sparse.csr_matrix((np.ones(2 * len(e)), (e.reshape(-1), e[:, ::-1].reshape(-1))), shape=(n, n))
    rim = np.zeros(n, dtype=bool)
    rim[e[~np.isin(e[:, 1] * n + e[:, 0], e[:, 0] * n + e[:, 1])].reshape(-1)] = True  # walked one way only
    taker = np.full(n, -1)
    fixed = rim if keep is None else rim | np.asarray(keep, dtype=bool)
    taker[fixed] = np.flatnonzero(fixed)
    before = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    normal = np.zeros_like(v)
    for k in range(3):
        np.add.at(normal, t[:, k], before)
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    for j in range(n):
        if taker[j] < 0:
            ring = sym.indices[sym.indptr[j]:sym.indptr[j + 1]]
            taker[j] = j
            ring = ring[taker[ring] < 0]
            taker[ring[normal[ring] @ normal[j] > FLAT]] = j
    while True:
        c = taker[t]
        kept = (c[:, 0] != c[:, 1]) & (c[:, 1] != c[:, 2]) & (c[:, 0] != c[:, 2])
        after = np.cross(v[c[:, 1]] - v[c[:, 0]], v[c[:, 2]] - v[c[:, 0]])
        over = kept & (np.einsum("ij,ij->i", before, after) <= 0)
        if not over.any():
            break
        moved = t[over][c[over] != t[over]]
        taker[moved] = moved
    c = c[kept]
    key = np.sort(c, axis=1)
    turn = np.argmin(c, axis=1)  # each triangle started at its smallest corner: its winding's parity
    second = np.take_along_axis(c, ((turn + 1) % 3)[:, None], axis=1)[:, 0]
    parity = (second == key[:, 1]).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    ways = np.zeros((len(first), 2), dtype=np.int64)
    np.add.at(ways, (inverse, parity), 1)
    single = (ways[:, 0] == 0) | (ways[:, 1] == 0)
    return c[np.sort(first[single])]


def _other_corners(triangles: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """For each corner ``c = 3 t + i`` in ``corners``' order, triangle ``t``'s corners ``i + 1`` and ``i + 2``
    (mod 3), (len(corners), 2) int32."""
    t, i = corners // 3, corners % 3
    return np.stack([triangles[t, (i + 1) % 3], triangles[t, (i + 2) % 3]], axis=1).astype(np.int32)


def _closed(triangles: np.ndarray, extra, offset: np.ndarray, v: np.ndarray) -> tuple:
    """(closed and consistently wound, signed volume at rest) with each copied vertex taken as its original."""
    n_rig = len(v)
    canon = np.arange(n_rig + extra.shape[0])
    rows = np.diff(extra.indptr)
    copy = (rows == 1) & (np.abs(extra.data[np.minimum(extra.indptr[:-1], len(extra.data) - 1)] - 1.0) < 1e-12) & \
        (np.abs(offset).max(axis=1) == 0)
    canon[n_rig + np.flatnonzero(copy)] = extra.indices[extra.indptr[:-1][copy]]
    t = canon[triangles]
    directed = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    key = directed[:, 0] * len(canon) + directed[:, 1]
    back = directed[:, 1] * len(canon) + directed[:, 0]
    unique, counts = np.unique(key, return_counts=True)
    closed = bool((counts == 1).all() and np.isin(back, unique).all())
    p = np.concatenate([v, extra @ v + offset])
    a, b, c = p[triangles[:, 0]], p[triangles[:, 1]], p[triangles[:, 2]]
    return closed, float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


# --------------------------------------------------------------------------- a model on the face

def marker_order(names, rig) -> np.ndarray:
    """Indices into ``names`` (a model's markers) in the rig's marker order: by name, else as they are."""
    names = tuple(str(n) for n in names)
    if set(names) >= set(rig.marker_names):
        return np.array([names.index(n) for n in rig.marker_names])
    if len(names) == rig.n_markers:
        return np.arange(rig.n_markers)
    missing = sorted(set(rig.marker_names) - set(names))
    raise MotionError(f"the face's markers {', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''} are not "
                      f"the model's ({len(names)} markers)")


def face_basis(model, rig, geometry: FaceGeometry) -> tuple:
    """``C`` and the ``G_i`` of a marker model on a rig: ``V = C + sum_i c_i G_i`` in the head's frame.

    Parameters
    ----------
    model : MotionICA
        Fitted on marker takes (``representation == "markers"``), with the
        head's motion taken off (:func:`rtedit.decompose.marker_takes.join_takes`).
    rig : FaceRig
    geometry : FaceGeometry
        Of ``rig`` (:func:`face_geometry`).

    Returns
    -------
    geometry : FaceGeometry
        ``geometry`` with its parts placed in the model's head frame (the
        rest frame moved by the rigid fit of the rig's rest markers onto
        the model's mean markers: the stable ones when the markers name
        them, else all).
    mean : ndarray of shape (n_vertices, 3)
        ``C``.
    basis : ndarray of shape (n_vertices, 3, k)
        ``G``: column ``i`` is ``W (P A)_i``, extended to the parts.
    """
    from rtedit.face.head_motion import STABLE_REGION, kabsch
    fd = model.data_
    if fd.representation != "markers":
        raise MotionError(f"a face is drawn from a marker model, not a {fd.representation!r} one")
    names = fd.reference.names
    order = marker_order(names, rig)
    k = model.n_components_
    mean = model.mean_.reshape(-1, 3)[order]
    mixing = model.mixing_.reshape(-1, 3, k)[order]
    stable = [int(np.flatnonzero(order == i)[0]) for i in fd.reference.regions.get(STABLE_REGION, ())
              if i in order]
    anchors = np.array(stable if len(stable) >= 3 else range(rig.n_markers))
    r, t = kabsch(rig.rest_markers[anchors], mean[anchors][None], np.ones((1, len(anchors))))
    geometry = geometry.aligned(r[0], t[0])
    w = rig.weights
    c = geometry.extend(rig.map.apply(mean))
    g = geometry.extend_basis((w @ mixing.reshape(rig.n_markers, -1)).reshape(rig.n_vertices, 3, k))
    return geometry, c, g


def model_heads(model) -> np.ndarray:
    """The head's rigid transform on every row of a marker model, (n_frames, 4, 4), column vectors.

    Each joined take's head motion (the one its markers were brought out of)
    on its rows; identity for takes that had none.
    """
    fd = model.data_
    out = np.tile(np.eye(4), (fd.n_frames, 1, 1))
    for (start, stop), take in zip(fd.frame_ranges, getattr(fd, "takes", ())):
        if take.head is not None:
            out[start:stop, :3, :3] = take.head.rotations
            out[start:stop, :3, 3] = take.head.translations
    return out


def influence(basis: np.ndarray, marker_vertices=None) -> np.ndarray:
    """``|G_i|`` per vertex, 0 to 1: each component over its largest at the markers (n_vertices, k).

    At the markers the map is exact (it interpolates them); away from them,
    far out on the neck, it extrapolates, and a weak component can move a
    vertex there more than any marker: such vertices read 1, so that the
    scale is what the markers measured. Without ``marker_vertices`` each
    component is scaled to its largest anywhere.
    """
    m = np.linalg.norm(np.asarray(basis, dtype=np.float64), axis=1)
    ref = m if marker_vertices is None else m[np.asarray(marker_vertices)]
    return np.clip(m / np.maximum(ref.max(axis=0, keepdims=True), 1e-300), 0.0, 1.0)
