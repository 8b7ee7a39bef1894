"""Ground truth for the marker-to-mesh map: known expressions of the built-in face, marker layouts, errors.

The true mesh of an expression is the ICT face under ARKit-style weights;
its markers are the mesh at the marker vertices; a map is judged by the mean
per-vertex distance of the mesh it makes from the true mesh, over the narrow
face area (the first 6,706 vertices) and beyond it (the rest of the head),
beside the baseline map computed on the same markers. Used by the tests
(``tests/test_face_rbf.py``) and the benchmark (``benchmarks/bench_face_rbf.py``).
"""

from __future__ import annotations

import numpy as np

# The issue's four first, then the others rtedit checks.
ISSUE_EXPRESSIONS = ("jaw open", "sad", "smile with blink", "angry")
FARTHEST_POINT_STARTS = (0, 1000, 3000, 5000)


def truth_expressions(face) -> dict:
    """Expression name -> weight vector over ``face.expression_names``.

    ``sad``, ``angry``, ``happy`` and ``surprised`` are the synthetic takes'
    emotion shapes at full intensity (:data:`rtedit.synth.face.EMOTION_SHAPES`);
    the speech shapes are the takes' visemes ``aa`` and ``U`` (oo).
    """
    from rtedit.synth.face import EMOTION_SHAPES

    def w(shapes, **more):
        out = dict(shapes)
        for name, value in more.items():
            for s in ((name + "_L", name + "_R") if name + "_L" in face.expression_names else (name,)):
                out[s] = value
        return face.weight_vector(out)

    return {
        "jaw open": w({}, jawOpen=1.0),
        "sad": w(EMOTION_SHAPES["sad"]),
        "smile with blink": w(EMOTION_SHAPES["happy"], eyeBlink=1.0),
        "angry": w(EMOTION_SHAPES["angry"]),
        "surprised": w(EMOTION_SHAPES["surprised"]),
        "speech aa": w({}, jawOpen=0.38, mouthLowerDown=0.11, mouthStretch=0.05),
        "speech oo": w({}, jawOpen=0.28, mouthLowerDown=0.08, mouthFunnel=0.45, mouthPucker=0.63),
        "blink": w({}, eyeBlink=1.0),
    }


def farthest_point_markers(points: np.ndarray, n: int, start: int) -> np.ndarray:
    """``n`` indices of ``points`` by farthest-point sampling (Euclidean) from ``start``."""
    idx = [int(start)]
    d = np.linalg.norm(points - points[start], axis=1)
    for _ in range(n - 1):
        i = int(d.argmax())
        idx.append(i)
        d = np.minimum(d, np.linalg.norm(points - points[i], axis=1))
    return np.array(idx)


def marker_layouts(face, starts=FARTHEST_POINT_STARTS, n: int = 109) -> dict:
    """Layout name -> marker vertices: rtedit's own, farthest-point layouts of the narrow face area, the
    68 Multi-PIE landmarks."""
    from rtedit.face.layout import default_layout
    narrow = face.vertices[: face.narrow_face_vertex_count]
    out = {"built-in": default_layout().vertices}
    for s in starts:
        out[f"farthest-point from {s}"] = farthest_point_markers(narrow, n, s)
    out["landmarks 68"] = face.landmarks_multipie68
    return out


def map_errors(face, marker_vertices, weights: dict, expressions: dict) -> dict:
    """``{(expression, map name): (narrow-area mean error, beyond mean error, narrow-area mean motion)}`` in
    the mesh's unit, for maps ``{name: W}`` on the markers ``marker_vertices``."""
    v, narrow, mk = face.vertices, face.narrow_face_vertex_count, np.asarray(marker_vertices)
    out = {}
    for name, wt in expressions.items():
        truth = face.deform(wt)
        motion = np.linalg.norm(truth - v, axis=1)[:narrow].mean()
        for map_name, w in weights.items():
            e = np.linalg.norm(v + w @ (truth[mk] - v[mk]) - truth, axis=1)
            out[name, map_name] = (float(e[:narrow].mean()), float(e[narrow:].mean()), float(motion))
    return out


def lip_ratio(face, moved: np.ndarray) -> float:
    """How far the upper lip moves against the lower lip (mean over the Multi-PIE lip landmarks: 49-53
    and 61-63 upper, 55-59 and 65-67 lower)."""
    lm = face.landmarks_multipie68
    upper, lower = lm[[49, 50, 51, 52, 53, 61, 62, 63]], lm[[55, 56, 57, 58, 59, 65, 66, 67]]
    v = face.vertices
    return float(np.linalg.norm(moved[upper] - v[upper], axis=1).mean()
                 / np.linalg.norm(moved[lower] - v[lower], axis=1).mean())
