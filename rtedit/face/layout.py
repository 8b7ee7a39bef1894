"""rtedit's own 109-marker layout on the built-in ICT face.

Like a mocap session's, the layout is dense around the mouth and covers the
brows, eyelids, cheeks, jaw and forehead, with stable markers (nose bridge,
top of the forehead, temples, head) that the face's expressions hardly move,
for taking off the head's rigid motion. Each marker is a vertex of the mesh,
so at rest it sits exactly on it.

The layout is built from the mesh, deterministically (:func:`build_layout`):

1. Anchors on the Multi-PIE landmarks of the mesh: the outer and inner lip
   lines (upper lip 49-53, 61-63; lower lip 55-59, 65-67; corners 48, 54),
   the brows (17-26), the eye openings (36-47), the face contour from jaw
   angle to jaw angle (3-13) and the nose bridge and wings (27, 28, 31, 35).
2. Markers at points placed relative to those landmarks (philtrum, below the
   lower lip, chin, above the brows, the upper-lid creases), each snapped to
   the nearest front-facing vertex; stable markers at the vertex the
   expression shapes move least near their place.
3. Farthest-point fill of the remaining places in the mouth ring, the
   cheeks, the forehead and under the chin (a jaw opening moves it; the
   map from markers to the mesh would extrapolate there), on the subject's
   left half, away from every marker already placed, mirrored to the right
   half (the mesh is symmetric).

Names end in ``_L`` (subject's left, +X), ``_R`` or ``_C`` (midline), with a
number counting outwards where a side has several. Each marker has one
label in :data:`LABELS` (or ``"other"``, for markers of a user's map that
no label was given for); :attr:`MarkerLayout.regions` groups them by label,
except that ``mouth`` holds the lips too (the mouth area as a whole).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from rtedit.errors import FileFormatError, MotionError

LABELS = ("mouth", "upper_lip", "lower_lip", "jaw", "brows", "eyelids", "cheeks", "forehead", "stable")
FORMAT = "rtedit-markers/1"
N_MARKERS = 109
MIDLINE = 0.4  # cm: vertices nearer the midline are not mirrored in the fill


@dataclass(frozen=True, eq=False)
class MarkerLayout:
    """Named markers on a face mesh, each at a vertex.

    Parameters
    ----------
    names : tuple of str
    vertices : ndarray of shape (n_markers,)
        Vertex index of each marker.
    labels : tuple of str
        Region label of each marker, one of :data:`LABELS`.
    """

    names: tuple
    vertices: np.ndarray
    labels: tuple

    def __post_init__(self):
        names, labels = tuple(str(n) for n in self.names), tuple(str(r) for r in self.labels)
        v = np.array(self.vertices, dtype=np.int64).reshape(-1)
        if not (len(names) == len(v) == len(labels)):
            raise MotionError(f"{len(names)} names, {len(v)} vertices and {len(labels)} labels for a marker layout")
        if len(set(names)) != len(names):
            raise MotionError("marker names must be unique")
        bad = sorted(set(labels) - set(LABELS) - {"other"})
        if bad:
            raise MotionError(f"unknown region label {bad[0]!r}; labels are {', '.join(LABELS)}")
        v.setflags(write=False)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "labels", labels)
        object.__setattr__(self, "vertices", v)

    def __len__(self) -> int:
        return len(self.names)

    @property
    def regions(self) -> dict:
        """Region name -> tuple of marker indices; ``mouth`` includes ``upper_lip`` and ``lower_lip``.
        Markers labelled ``"other"`` belong to no region."""
        out = {}
        for region in LABELS:
            members = ("mouth", "upper_lip", "lower_lip") if region == "mouth" else (region,)
            out[region] = tuple(i for i, r in enumerate(self.labels) if r in members)
        return out

    def counts(self) -> dict:
        """Markers per label (each marker counted once)."""
        return {r: self.labels.count(r) for r in LABELS}

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise MotionError(f"no marker named {name!r}") from None

    def positions(self, vertices) -> np.ndarray:
        """Marker positions on a mesh: (..., n_markers, 3) from vertices (..., n_vertices, 3)."""
        return np.asarray(vertices)[..., self.vertices, :]

    def to_json(self) -> dict:
        """The marker map, ``{marker name: vertex index}`` (the ``markers.json`` of ``rtedit demo face``)."""
        return {n: int(v) for n, v in zip(self.names, self.vertices)}

    def to_json_text(self) -> str:
        return json.dumps(self.to_json(), indent=1) + "\n"

    @classmethod
    def from_json(cls, data: dict, labels: dict | None = None, where: str = "marker map") -> "MarkerLayout":
        """A layout from a marker map ``{name: vertex index}`` (as :meth:`to_json` writes).

        ``labels`` (name -> label) gives the regions; without it, names of
        the built-in layout take its labels and any other name is ``"other"``.
        """
        if not isinstance(data, dict) or not data:
            raise FileFormatError("must be a non-empty JSON object from marker name to vertex index", where)
        for name, v in data.items():
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise FileFormatError(f"marker {name!r}: the vertex index must be a whole number >= 0, not {v!r}",
                                      where)
        if labels is None:
            labels = dict(zip(default_layout().names, default_layout().labels))
        return cls(tuple(data), np.array(list(data.values())), tuple(labels.get(n, "other") for n in data))


def vertex_normals(vertices: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals of a quad mesh."""
    v = vertices
    n = np.cross(v[quads[:, 2]] - v[quads[:, 0]], v[quads[:, 3]] - v[quads[:, 1]])
    out = np.zeros_like(v)
    for k in range(4):
        np.add.at(out, quads[:, k], n)
    return out / np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-12)


class _Builder:
    """Places markers one by one; every choice is a deterministic function of the mesh."""

    def __init__(self, face):
        self.face = face
        self.v = face.vertices
        self.lm = face.landmarks_multipie68
        self.narrow = np.arange(face.narrow_face_vertex_count)
        self.front = np.flatnonzero(vertex_normals(self.v, face.quads)[:, 2] > 0.3)
        self.front_narrow = self.front[self.front < face.narrow_face_vertex_count]
        mirrored = self.v * [-1.0, 1.0, 1.0]
        from scipy.spatial import cKDTree
        self.mirror = cKDTree(self.v).query(mirrored)[1]
        self.motion = np.linalg.norm(face.expression_deltas, axis=2).max(axis=0)
        self.names, self.vertices, self.labels = [], [], []

    def P(self, k):
        return self.v[self.lm[k]]

    def add(self, name, vertex, label):
        vertex = int(vertex)
        if vertex in self.vertices:
            other = self.names[self.vertices.index(vertex)]
            raise MotionError(f"marker {name} would share vertex {vertex} with {other}")
        self.names.append(name)
        self.vertices.append(vertex)
        self.labels.append(label)

    def landmark(self, name, k, label):
        self.add(name, self.lm[k], label)

    def pair(self, stem, left_vertex, label):
        """A marker on the left (+X) side and its mirror on the right."""
        self.add(f"{stem}_L", left_vertex, label)
        self.add(f"{stem}_R", self.mirror[left_vertex], label)

    def snap_front(self, x, y, pool=None):
        """The front-facing vertex of ``pool`` nearest to (x, y) seen from the front."""
        pool = self.front_narrow if pool is None else pool
        d = (self.v[pool, 0] - x) ** 2 + (self.v[pool, 1] - y) ** 2
        return pool[int(np.argmin(d))]

    def stillest_near(self, point, radius, pool):
        """The vertex of ``pool`` within ``radius`` of ``point`` that the expression shapes move least."""
        near = pool[np.linalg.norm(self.v[pool] - point, axis=1) <= radius]
        if not len(near):
            raise MotionError(f"no vertex within {radius} of {np.round(point, 2)} for a stable marker")
        return near[int(np.argmin(self.motion[near] + 1e-6 * np.linalg.norm(self.v[near] - point, axis=1)))]

    def farthest(self, pool):
        """The vertex of ``pool`` farthest from every marker placed so far."""
        d = np.min(np.linalg.norm(self.v[pool][:, None] - self.v[self.vertices][None], axis=2), axis=1)
        return pool[int(np.argmax(d))]

    def fill(self, stem, label, pool, pairs):
        """Farthest-point fill on the left half of ``pool``, mirrored; numbered top to bottom."""
        pool = pool[self.v[pool, 0] > MIDLINE]
        placed = self.v[self.vertices]
        d = np.min(np.linalg.norm(self.v[pool][:, None] - placed[None], axis=2), axis=1)
        picks = []
        for _ in range(pairs):
            i = int(np.argmax(d))
            picks.append(pool[i])
            d = np.minimum(d, np.linalg.norm(self.v[pool] - self.v[pool[i]], axis=1))
        picks.sort(key=lambda p: (-round(float(self.v[p, 1]), 3), float(self.v[p, 0])))
        for k, p in enumerate(picks, 1):
            self.pair(f"{stem}{k}", p, label)


def build_layout(face) -> MarkerLayout:
    """The 109-marker layout on ``face`` (an ICT-topology :class:`~rtedit.face.ict.FaceMesh`)."""
    b = _Builder(face)
    v, P = b.v, b.P

    # Lips: the outer and inner lip lines, numbered from the midline outwards.
    for k, name in ((51, "UpperLip_C"), (52, "UpperLip_L1"), (50, "UpperLip_R1"), (53, "UpperLip_L2"),
                    (49, "UpperLip_R2"), (62, "UpperLipInner_C"), (63, "UpperLipInner_L"), (61, "UpperLipInner_R")):
        b.landmark(name, k, "upper_lip")
    for k, name in ((57, "LowerLip_C"), (56, "LowerLip_L1"), (58, "LowerLip_R1"), (55, "LowerLip_L2"),
                    (59, "LowerLip_R2"), (66, "LowerLipInner_C"), (65, "LowerLipInner_L"), (67, "LowerLipInner_R")):
        b.landmark(name, k, "lower_lip")
    b.landmark("MouthCorner_L", 54, "mouth")
    b.landmark("MouthCorner_R", 48, "mouth")
    b.add("Philtrum_C", b.snap_front(0.0, (P(33)[1] + P(51)[1]) / 2), "mouth")
    b.add("LowerMouth_C", b.snap_front(0.0, P(57)[1] - 0.9), "mouth")

    # Jaw: the face contour from jaw angle to jaw angle, and the front of the chin.
    b.landmark("Chin_C", 8, "jaw")
    for i, (kl, kr) in enumerate(((9, 7), (10, 6), (11, 5), (12, 4), (13, 3)), 1):
        b.landmark(f"Jaw_L{i}", kl, "jaw")
        b.landmark(f"Jaw_R{i}", kr, "jaw")
    b.add("ChinFront_C", b.snap_front(0.0, (P(8)[1] + P(57)[1]) / 2 - 0.5), "jaw")

    # Brows: the five landmarks per brow, from the inner end out, and two above each brow.
    for i, (kl, kr) in enumerate(((22, 21), (23, 20), (24, 19), (25, 18), (26, 17)), 1):
        b.landmark(f"Brow_L{i}", kl, "brows")
        b.landmark(f"Brow_R{i}", kr, "brows")
    for i, k in enumerate((23, 25), 1):
        b.pair(f"BrowUpper{i}", b.snap_front(P(k)[0], P(k)[1] + 0.9), "brows")

    # Eyelids: the eye opening's six landmarks per eye and the upper-lid crease.
    for name, kl, kr in (("EyeInner", 42, 39), ("UpperLid1", 43, 38), ("UpperLid2", 44, 37),
                         ("EyeOuter", 45, 36), ("LowerLid2", 46, 41), ("LowerLid1", 47, 40)):
        b.landmark(f"{name}_L", kl, "eyelids")
        b.landmark(f"{name}_R", kr, "eyelids")
    crease = (P(43) + P(44)) / 2
    b.pair("LidCrease", b.snap_front(crease[0], crease[1] + 0.45), "eyelids")

    # Stable: nose bridge, top of the forehead, temples, head top.
    face_front = b.front[b.front < face.face_vertex_count]
    b.landmark("NoseBridge_C", 27, "stable")
    b.landmark("NoseBone_C", 28, "stable")
    top = max(P(k)[1] for k in range(17, 27))
    b.add("HeadFront_C", b.stillest_near(v[b.snap_front(0.0, top + 4.0, face_front)], 0.6, face_front), "stable")
    b.pair("HeadFront", b.stillest_near(v[b.snap_front(P(24)[0], top + 3.6, face_front)], 0.6, face_front), "stable")
    temple = P(26) + [1.0, 0.3, -1.5]
    b.pair("Temple", b.stillest_near(temple, 0.8, np.arange(face.face_vertex_count)), "stable")
    head_top = np.array([0.0, v[:, 1].max(), v[np.argmax(v[:, 1]), 2]])
    b.add("HeadTop_C", b.stillest_near(head_top, 1.0, np.arange(face.n_vertices)), "stable")

    # Nose wings (cheeks: the sneer moves them).
    b.landmark("NoseWing_L", 35, "cheeks")
    b.landmark("NoseWing_R", 31, "cheeks")

    # Farthest-point fills: the mouth ring, the cheeks, the forehead.
    x, y = v[b.front_narrow, 0], v[b.front_narrow, 1]
    lips = v[b.lm[48:60]]
    to_lips = np.min(np.linalg.norm(v[b.front_narrow][:, None] - lips[None], axis=2), axis=1)
    ring = b.front_narrow[(to_lips > 0.6) & (to_lips < 1.4) & (y < P(33)[1] - 0.3)]
    b.fill("Mouth", "mouth", ring, 4)
    left_contour = b.lm[8:17]  # chin to the left ear, rising
    contour = np.interp(y, v[left_contour, 1], v[left_contour, 0])
    cheeks = b.front_narrow[(x > P(35)[0] + 0.3) & (y > P(54)[1] - 1.0) & (y < P(46)[1] - 0.8)
                            & (x < contour - 1.0) & (to_lips > 1.0)]
    b.fill("Cheek", "cheeks", cheeks, 8)
    forehead = b.front_narrow[(y > top + 1.1) & (y < top + 3.3) & (np.abs(x) < P(26)[0] - 0.3)]
    b.fill("Forehead", "forehead", forehead, 5)

    # Under the chin: a jaw opening moves it, and without markers there every map extrapolates the chin's
    # motion badly (the jaw's error falls from 0.55 to 0.45 of the baseline map's).
    under = b.narrow[v[b.narrow, 1] < P(8)[1] + 0.3]
    b.add("UnderChin_C", b.farthest(under[np.abs(v[under, 0]) < MIDLINE]), "jaw")
    b.fill("UnderChin", "jaw", under, 2)

    layout = MarkerLayout(tuple(b.names), np.array(b.vertices), tuple(b.labels))
    if len(layout) != N_MARKERS:
        raise MotionError(f"the layout has {len(layout)} markers, not {N_MARKERS}")
    order = np.argsort([LABELS.index(r) for r in layout.labels], kind="stable")
    return MarkerLayout(tuple(layout.names[i] for i in order), layout.vertices[order],
                        tuple(layout.labels[i] for i in order))


@lru_cache(maxsize=1)
def default_layout() -> MarkerLayout:
    """The 109-marker layout on the built-in face."""
    from rtedit.face.ict import load_default_face
    return build_layout(load_default_face())
