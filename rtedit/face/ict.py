"""The built-in face mesh: the ICT-FaceKit generic face and its expression shapes.

Units are centimetres, Y up, the face looking along +Z; the subject's left is
+X, and shapes ending in ``_L`` move the subject's left (+X) side. The first
``face_vertex_count`` (9,409) vertices are the face, the first
``narrow_face_vertex_count`` (6,706) of those the narrow face area (no ears,
no neck, no forehead top), then head and neck. The mouth and eyes are open
holes. An expression is ``vertices + sum_e w_e * expression_deltas[e]`` with
ARKit-style weights ``w_e`` in 0..1.

The shipped copy (``rtedit.face_assets/ict_face.npz``, made by
``tools/make_face_asset.py`` from the ICT-FaceKit's MIT-licensed data) keeps
every vertex bit for bit and stores the deltas in int16 steps of 2e-4 cm
(at most 1e-4 cm off per coordinate).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from rtedit.errors import FileFormatError, MotionError

ASSET_PACKAGE = "rtedit.face_assets"
ASSET_NAME = "ict_face.npz"
FORMAT = "rtedit-face/1"
NARROW_FACE_VERTEX_COUNT = 6706


def _frozen(a, dtype):
    a = np.ascontiguousarray(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class FaceMesh:
    """A neutral face mesh with linear expression shapes.

    Parameters
    ----------
    vertices : ndarray of shape (n_vertices, 3)
        The neutral face.
    quads : ndarray of shape (n_quads, 4)
        Vertex indices, counter-clockwise seen from outside.
    expression_names : tuple of str
    expression_deltas : ndarray of shape (n_expressions, n_vertices, 3)
        Offsets added to ``vertices`` at weight 1 (float32).
    landmarks_multipie68 : ndarray of shape (68,)
        Vertex index of each Multi-PIE landmark (0-based: 48-59 the outer
        lip line, 60-67 the inner; 49-53 and 61-63 upper lip, 55-59 and
        65-67 lower lip).
    face_vertex_count, narrow_face_vertex_count : int
    units : str
    """

    vertices: np.ndarray
    quads: np.ndarray
    expression_names: tuple
    expression_deltas: np.ndarray
    landmarks_multipie68: np.ndarray
    face_vertex_count: int
    narrow_face_vertex_count: int = NARROW_FACE_VERTEX_COUNT
    units: str = "cm"

    def __post_init__(self):
        v = _frozen(self.vertices, np.float64)
        if v.ndim != 2 or v.shape[1] != 3:
            raise MotionError(f"vertices must have shape (n, 3), got {v.shape}")
        q = _frozen(self.quads, np.int64)
        if q.ndim != 2 or q.shape[1] != 4 or (q.size and (q.min() < 0 or q.max() >= len(v))):
            raise MotionError(f"quads must have shape (n, 4) with indices below {len(v)}")
        names = tuple(str(n) for n in self.expression_names)
        d = _frozen(self.expression_deltas, np.float32)
        if d.shape != (len(names), len(v), 3):
            raise MotionError(f"expression_deltas must have shape ({len(names)}, {len(v)}, 3), got {d.shape}")
        lm = _frozen(self.landmarks_multipie68, np.int64)
        if lm.shape != (68,) or lm.min() < 0 or lm.max() >= len(v):
            raise MotionError("landmarks_multipie68 must be 68 vertex indices")
        for k, v_ in (("vertices", v), ("quads", q), ("expression_names", names), ("expression_deltas", d),
                      ("landmarks_multipie68", lm)):
            object.__setattr__(self, k, v_)
        object.__setattr__(self, "face_vertex_count", int(self.face_vertex_count))
        object.__setattr__(self, "narrow_face_vertex_count", int(self.narrow_face_vertex_count))

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def triangles(self) -> np.ndarray:
        """Each quad split along its 0-2 diagonal: (2 * n_quads, 3)."""
        q = self.quads
        return np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])

    def expression_index(self, name: str) -> int:
        try:
            return self.expression_names.index(name)
        except ValueError:
            raise MotionError(f"no expression shape {name!r}; the face has {', '.join(self.expression_names)}") \
                from None

    def weight_vector(self, weights: dict) -> np.ndarray:
        """A dict ``{shape name: weight}`` as a vector over :attr:`expression_names`."""
        w = np.zeros(len(self.expression_names))
        for name, value in weights.items():
            w[self.expression_index(name)] += value
        return w

    def deform(self, weights, vertices=None) -> np.ndarray:
        """The mesh under expression weights.

        Parameters
        ----------
        weights : dict of str to float, or ndarray of shape (..., n_expressions)
        vertices : index array, optional
            Only these vertices (e.g. the markers').

        Returns
        -------
        ndarray of shape (..., n_vertices or len(vertices), 3)
        """
        if isinstance(weights, dict):
            weights = self.weight_vector(weights)
        w = np.asarray(weights, dtype=np.float64)
        if w.shape[-1:] != (len(self.expression_names),):
            raise MotionError(f"weights must end in {len(self.expression_names)} expression weights, got {w.shape}")
        base, deltas = self.vertices, self.expression_deltas
        if vertices is not None:
            base, deltas = base[vertices], deltas[:, vertices]
        flat = w.reshape(-1, w.shape[-1]) @ deltas.reshape(len(deltas), -1).astype(np.float64)
        return base + flat.reshape(w.shape[:-1] + base.shape)


def load_face(path) -> FaceMesh:
    """Read a face NPZ: rtedit's asset (int16 deltas) or the ICT-FaceKit export (float32 deltas)."""
    try:
        with (path.open("rb") if hasattr(path, "open") else open(path, "rb")) as f:
            z = np.load(f, allow_pickle=False)
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError) as e:
        raise FileFormatError(f"not a readable face NPZ ({e})", str(path)) from None
    missing = [k for k in ("neutral", "quads", "expression_names", "landmarks_multipie68", "face_vertex_count")
               if k not in data]
    if "expression_deltas" not in data and "expression_deltas_int16" not in data:
        missing.append("expression_deltas")
    if missing:
        raise FileFormatError(f"a face NPZ needs {', '.join(missing)}", str(path))
    if "expression_deltas_int16" in data:
        deltas = data["expression_deltas_int16"].astype(np.float32) * np.float32(data["expression_delta_step"])
    else:
        deltas = data["expression_deltas"]
    return FaceMesh(data["neutral"], data["quads"], tuple(data["expression_names"]), deltas,
                    data["landmarks_multipie68"], int(data["face_vertex_count"]),
                    int(data.get("narrow_face_vertex_count", NARROW_FACE_VERTEX_COUNT)),
                    str(data.get("units", "cm")))


@lru_cache(maxsize=1)
def load_default_face() -> FaceMesh:
    """The built-in ICT face (read once; the arrays are read-only)."""
    return load_face(resources.files(ASSET_PACKAGE).joinpath(ASSET_NAME))
