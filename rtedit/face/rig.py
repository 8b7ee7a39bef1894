"""A face mesh driven by markers: :class:`FaceRig`.

A rig holds a rest mesh, the vertex each marker sits on, and the marker-to-
mesh map ``W`` of :mod:`rtedit.face.rbf` (opening-aware by default), so that
``rig.deform(markers)`` gives the mesh for marker positions. Rigs come from:

- :meth:`FaceRig.default`: the built-in ICT face and rtedit's 109 markers;
- :meth:`FaceRig.landmarks68`: the ICT face with the 68 Multi-PIE landmarks
  as markers (what OpenFace tracks, :mod:`rtedit.io.openface`);
- :meth:`FaceRig.from_obj`: any OBJ mesh (triangles or quads) with a marker
  map (JSON, marker name -> vertex index) or, without one, the markers'
  rest positions, aligned and snapped to vertices;
- :meth:`FaceRig.mediapipe`: MediaPipe's canonical face, its 468 vertices
  the face landmarker's 468 landmarks, with the mouth and eyes cut open (the
  mesh comes as one sheet).

Markers recorded on another face, in another unit or pose, go through
:meth:`FaceRig.retarget` first: a similarity fit of a reference frame onto
the rig's rest markers, then each frame's displacement from the reference
added to the rest markers.
"""

from __future__ import annotations

import json
import os
from functools import lru_cache

import numpy as np

from rtedit.errors import FileFormatError, MotionError
from rtedit.face import rbf
from rtedit.motion.point_motion import PointMotion
from rtedit.io.file_bytes import read_bytes

# MediaPipe face-mesh contours in walking order (the FACEMESH_LIPS inner line and FACEMESH_*_EYE lists of
# MediaPipe's face_mesh_connections): each is cut open as an opening.
MEDIAPIPE_CONTOURS = {
    "mouth": (78, 191, 80, 81, 82, 13, 312, 311, 310, 415, 308, 324, 318, 402, 317, 14, 87, 178, 88, 95),
    "right_eye": (33, 246, 161, 160, 159, 158, 157, 173, 133, 155, 154, 153, 145, 144, 163, 7),
    "left_eye": (263, 466, 388, 387, 386, 385, 384, 398, 362, 382, 381, 380, 374, 373, 390, 249),
}
MEDIAPIPE_REGIONS = {"mouth": "lips", "right_eye": "right_eye", "left_eye": "left_eye"}
MEDIAPIPE_LANDMARKS = 468


def vertex_normals(vertices: np.ndarray, faces) -> np.ndarray:
    """Area-weighted unit vertex normals of any polygon mesh."""
    v = np.asarray(vertices, dtype=np.float64)
    t = rbf.triangulate(faces)
    n = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    out = np.zeros_like(v)
    for k in range(3):
        np.add.at(out, t[:, k], n)
    return out / np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-300)


def cut_openings(vertices, faces, contours) -> np.ndarray:
    """Remove the faces that cover closed contours (a mouth, eyes drawn shut by a one-sheet mesh).

    Each contour's edges cut the mesh; the faces reached from one side
    without crossing a contour edge form a patch, and the smallest patch
    (by area) along each contour is the cover that is removed. A contour
    that already runs along a hole separates nothing and removes nothing.

    Parameters
    ----------
    vertices : ndarray of shape (n_vertices, 3)
    faces : ndarray of shape (n_faces, k) or a list of polygons
    contours : iterable of vertex-index sequences, each a closed loop in walking order

    Returns
    -------
    ndarray of int, the indices of the faces kept
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    v = np.asarray(vertices, dtype=np.float64)
    polys = [tuple(int(i) for i in f) for f in faces]
    cut = set()
    loops = []
    for contour in contours:
        loop = [int(i) for i in contour]
        edges = {(min(a, b), max(a, b)) for a, b in zip(loop, loop[1:] + loop[:1])}
        loops.append(edges)
        cut |= edges
    owner: dict = {}
    for k, f in enumerate(polys):
        for a, b in zip(f, f[1:] + f[:1]):
            owner.setdefault((min(a, b), max(a, b)), []).append(k)
    rows, cols = [], []
    for edge, fs in owner.items():
        if edge not in cut:
            for i in fs[1:]:
                rows.append(fs[0])
                cols.append(i)
    n = len(polys)
    _, label = connected_components(coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n)), directed=False)
    area = np.zeros(label.max() + 1)
    for k, f in enumerate(polys):
        p = v[list(f)]
        area[label[k]] += 0.5 * np.linalg.norm(np.cross(p[1:-1] - p[0], p[2:] - p[0]), axis=1).sum()
    drop = set()
    for edges in loops:
        sides = {int(label[k]) for e in edges for k in owner.get(e, ())}
        if len(sides) >= 2:
            drop.add(min(sides, key=lambda c: area[c]))
    return np.array([k for k in range(n) if label[k] not in drop], dtype=np.int64)


def _read_json(path):
    text = read_bytes(path, FileFormatError)
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise FileFormatError(f"not JSON: {e.msg}", os.fspath(path), e.lineno, e.colno) from None
    except UnicodeDecodeError as e:
        raise FileFormatError(f"not JSON: not UTF-8 text (byte {e.start})", os.fspath(path)) from None


class FaceRig:
    """A face mesh that markers move (see the module text).

    Parameters
    ----------
    vertices : ndarray of shape (n_vertices, 3)
        The rest mesh.
    faces : ndarray of shape (n_faces, 3 or 4), or a list of polygons
    marker_vertices : ndarray of int, shape (n_markers,)
        The vertex each marker sits on.
    marker_names : sequence of str, optional
        Default ``M1, M2, ...``.
    openings : list of vertex loops, optional
        The mouth and eye rims, when :func:`rtedit.face.rbf.find_openings`
        would get them wrong.
    method : ``"opening-aware"`` or ``"euclidean"``
        The map: :func:`rtedit.face.rbf.opening_aware_weights` or the
        baseline :func:`rtedit.face.rbf.euclidean_rbf_weights`.
    prior : rtedit.face.shape_prior.ShapePrior, optional
        The mesh's expression shapes, for the opening-aware map.
    """

    def __init__(self, vertices, faces, marker_vertices, *, marker_names=None, openings=None,
                 method: str = "opening-aware", prior=None):
        v = np.asarray(vertices, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != 3 or not np.isfinite(v).all():
            raise MotionError(f"vertices must be finite with shape (n, 3), got {v.shape}")
        if method not in ("opening-aware", "euclidean"):
            raise MotionError(f"method must be 'opening-aware' or 'euclidean', not {method!r}")
        mk = rbf._check_markers(len(v), marker_vertices)
        names = tuple(f"M{i + 1}" for i in range(len(mk))) if marker_names is None else \
            tuple(str(n) for n in marker_names)
        if len(names) != len(mk):
            raise MotionError(f"{len(names)} marker names for {len(mk)} markers")
        if len(set(names)) != len(names):
            raise MotionError("marker names must be unique")
        self.faces = faces if not isinstance(faces, np.ndarray) else np.array(faces, dtype=np.int64)
        if isinstance(self.faces, np.ndarray):
            self.faces.setflags(write=False)
        self.marker_names = names
        self.method = method
        if method == "opening-aware":
            self.model = rbf.SurfaceModel(v, faces, openings)
            w = rbf.opening_aware_weights(v, faces, mk, model=self.model, prior=prior)
        else:
            self.model = None
            w = rbf.euclidean_rbf_weights(v[mk], v)
        self.map = rbf.MarkerMap(w, v, mk)

    # ------------------------------------------------------------------ properties
    @property
    def vertices(self) -> np.ndarray:
        return self.map.rest_vertices

    @property
    def marker_vertices(self) -> np.ndarray:
        return self.map.marker_vertices

    @property
    def weights(self) -> np.ndarray:
        """``W``, (n_vertices, n_markers)."""
        return self.map.weights

    @property
    def rest_markers(self) -> np.ndarray:
        return self.map.rest_markers

    @property
    def n_markers(self) -> int:
        return len(self.marker_vertices)

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def openings(self) -> list:
        """Rim loops of the openings the map knows (none for the Euclidean map)."""
        return [] if self.model is None else list(self.model.openings)

    def __repr__(self) -> str:
        return (f"FaceRig({self.n_vertices} vertices, {self.n_markers} markers, {len(self.openings)} openings, "
                f"{self.method})")

    # ------------------------------------------------------------------ driving
    def _positions(self, markers) -> np.ndarray:
        if isinstance(markers, PointMotion):
            markers = self._reorder(markers)
        x = np.asarray(markers, dtype=np.float64)
        if x.ndim == 2:
            x = x[None]
        if x.ndim != 3 or x.shape[1:] != (self.n_markers, 3):
            raise MotionError(f"markers must have shape (frames, {self.n_markers}, 3), got {np.shape(markers)}")
        return x

    def _reorder(self, points: PointMotion) -> np.ndarray:
        """A PointMotion's positions in the rig's marker order (by name when all names match)."""
        if set(points.names) >= set(self.marker_names):
            order = [points.names.index(n) for n in self.marker_names]
            return points.positions[:, order]
        if points.n_points == self.n_markers:
            return points.positions
        missing = sorted(set(self.marker_names) - set(points.names))
        raise MotionError(f"the rig's markers {', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''} are "
                          f"not in the data ({points.n_points} points)")

    def deform(self, markers) -> np.ndarray:
        """The mesh for marker positions.

        Parameters
        ----------
        markers : ndarray of shape (n_frames, n_markers, 3) or (n_markers, 3), or a PointMotion
            In the rig's frame and unit (see :meth:`retarget`); a PointMotion
            is matched by marker name when it has every name of the rig.

        Returns
        -------
        ndarray of shape (n_frames, n_vertices, 3)
        """
        return self.map.apply(self._positions(markers))

    def retarget(self, markers, reference=0, *, scaling: bool = True) -> np.ndarray:
        """Markers recorded on another face or in another frame, as displacements of the rig's rest markers.

        The reference (a frame index, or marker positions (n_markers, 3): the
        performer's neutral face) is fitted onto the rig's rest markers by a
        similarity (Procrustes); every frame goes through the same similarity
        and its displacement from the reference is added to the rest markers,
        so the reference gives the rest mesh and head motion is kept.

        Returns
        -------
        ndarray of shape (n_frames, n_markers, 3)
        """
        x = self._positions(markers)
        ref = x[int(reference)] if np.ndim(reference) == 0 else np.asarray(reference, dtype=np.float64)
        if ref.shape != (self.n_markers, 3) or not np.isfinite(ref).all():
            raise MotionError(f"the reference must be {self.n_markers} finite marker positions")
        s, r, t = rbf.similarity_procrustes(ref, self.rest_markers, scaling=scaling)
        return self.rest_markers + s * (x - ref) @ r.T

    def drive(self, markers, reference=0) -> np.ndarray:
        """:meth:`deform` after :meth:`retarget`."""
        return self.map.apply(self.retarget(markers, reference))

    # ------------------------------------------------------------------ rigs
    @classmethod
    def default(cls) -> "FaceRig":
        """The built-in ICT face with rtedit's 109 markers (:func:`rtedit.face.layout.default_layout`)."""
        return _default_rig()

    @classmethod
    def landmarks68(cls) -> "FaceRig":
        """The built-in ICT face with the 68 Multi-PIE landmarks as markers (OpenFace's), named as
        :func:`rtedit.io.openface.read_openface_csv` names them."""
        return _landmarks_rig()

    @classmethod
    def from_obj(cls, path, marker_map=None, *, rest_markers=None, anchors=None, scale: float = 1.0,
                 openings=None, method: str = "opening-aware") -> "FaceRig":
        """A rig on an OBJ mesh.

        Parameters
        ----------
        path : str or os.PathLike
            The mesh, triangles or quads (:func:`rtedit.io.obj.read_obj`).
        marker_map : path, dict or None
            JSON object ``{marker name: vertex index}`` (a file or the dict).
        rest_markers : ndarray of shape (n_markers, 3), or PointMotion, optional
            Without a map: the markers at rest (a PointMotion's first frame),
            aligned to the mesh and snapped to vertices
            (:func:`rtedit.face.rbf.snap_markers`, with ``anchors`` and
            ``scale``).
        """
        from rtedit.face.layout import MarkerLayout
        from rtedit.io.obj import read_obj
        mesh = read_obj(path)
        n = mesh.n_vertices
        if marker_map is not None:
            where = os.fspath(marker_map) if not isinstance(marker_map, dict) else "marker map"
            data = marker_map if isinstance(marker_map, dict) else _read_json(marker_map)
            layout = MarkerLayout.from_json(data, labels={}, where=where)
            bad = [name for name, v in zip(layout.names, layout.vertices) if v >= n]
            if bad:
                raise FileFormatError(f"marker {bad[0]!r} names vertex {int(layout.vertices[layout.names.index(bad[0])])}"
                                      f", but {os.fspath(path)} has {n} vertices (0..{n - 1})", where)
            return cls(mesh.vertices, mesh.faces, layout.vertices, marker_names=layout.names, openings=openings,
                       method=method)
        if rest_markers is None:
            raise MotionError("a rig on an OBJ needs a marker map (marker name -> vertex index) or the markers' "
                              "rest positions to snap onto the mesh")
        names = None
        if isinstance(rest_markers, PointMotion):
            names = rest_markers.names
            rest_markers = rest_markers.positions[0]
        snap = rbf.snap_markers(rest_markers, mesh.vertices, anchors=anchors, scale=scale,
                                normals=vertex_normals(mesh.vertices, mesh.faces))
        return cls(mesh.vertices, mesh.faces, snap.vertices, marker_names=names, openings=openings, method=method)

    @classmethod
    def mediapipe(cls, obj_path, regions_path=None, *, method: str = "opening-aware") -> "FaceRig":
        """MediaPipe's canonical face (``mediapipe_canonical_face.obj``): its 468 vertices are the
        landmarks and the markers (``mp000`` ... ``mp467``); the faces covering the inner lip line and the
        eyes are removed so that mouth and eyes open. With ``regions_path`` (``mediapipe_regions.json``)
        the contours are checked against its ``lips``, ``right_eye`` and ``left_eye`` sets."""
        from rtedit.io.obj import read_obj
        mesh = read_obj(obj_path)
        if mesh.n_vertices != MEDIAPIPE_LANDMARKS:
            raise FileFormatError(f"MediaPipe's canonical face has {MEDIAPIPE_LANDMARKS} vertices, this mesh "
                                  f"{mesh.n_vertices}", os.fspath(obj_path))
        if regions_path is not None:
            regions = _read_json(regions_path)
            for contour, region in MEDIAPIPE_REGIONS.items():
                members = set(regions.get(region, ())) if isinstance(regions, dict) else set()
                if not set(MEDIAPIPE_CONTOURS[contour]) <= members:
                    raise FileFormatError(f"region {region!r} does not hold MediaPipe's {contour} contour",
                                          os.fspath(regions_path))
        loops = [np.array(c) for c in MEDIAPIPE_CONTOURS.values()]
        kept = cut_openings(mesh.vertices, mesh.faces, loops)
        faces = np.asarray(mesh.faces)[kept] if isinstance(mesh.faces, np.ndarray) else \
            [mesh.faces[i] for i in kept]
        return cls(mesh.vertices, faces, np.arange(MEDIAPIPE_LANDMARKS),
                   marker_names=[f"mp{i:03d}" for i in range(MEDIAPIPE_LANDMARKS)], openings=loops, method=method)


@lru_cache(maxsize=1)
def _default_rig() -> FaceRig:
    from rtedit.face.ict import load_default_face
    from rtedit.face.shape_prior import ShapePrior
    from rtedit.face.layout import default_layout
    face, layout = load_default_face(), default_layout()
    return FaceRig(face.vertices, face.quads, layout.vertices, marker_names=layout.names,
                   prior=ShapePrior.of_face(face))


@lru_cache(maxsize=1)
def _landmarks_rig() -> FaceRig:
    from rtedit.face.ict import load_default_face
    from rtedit.face.shape_prior import ShapePrior
    from rtedit.io.openface import LANDMARK_NAMES
    face = load_default_face()
    return FaceRig(face.vertices, face.quads, face.landmarks_multipie68, marker_names=LANDMARK_NAMES,
                   prior=ShapePrior.of_face(face))
