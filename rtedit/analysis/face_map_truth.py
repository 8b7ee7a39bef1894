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


def held_out_expressions(face) -> dict:
    """Expression name -> weight vector: ten more, none used to choose the maps' settings (the held-out
    check of :func:`truth_expressions`' figures)."""
    both = lambda name, value: {name + "_L": value, name + "_R": value}  # noqa: E731
    return {name: face.weight_vector(shapes) for name, shapes in {
        "jaw left, pucker": {"jawLeft": 0.6, "mouthPucker": 0.5},
        "cheeks puffed": both("cheekPuff", 1.0),
        "half smile": {"mouthSmile_L": 0.8, "eyeSquint_L": 0.5, "cheekRaiser_L": 0.4},
        "stretch, brows down": {**both("mouthStretch", 0.7), **both("browDown", 0.5)},
        "look up": {**both("eyeLookUp", 1.0), **both("browOuterUp", 0.3)},
        "lips rolled in": {"mouthRollLower": 0.7, "mouthRollUpper": 0.7},
        "sneer": {**both("noseSneer", 0.8), **both("mouthUpperUp", 0.5)},
        "jaw forward, open": {"jawForward": 0.6, "jawOpen": 0.4},
        "wink": {"eyeBlink_R": 1.0, "cheekSquint_R": 0.4},
        "mouth right, shrug": {"mouthRight": 0.7, "mouthShrugUpper": 0.5, "mouthShrugLower": 0.5},
    }.items()}


def random_expressions(face, count: int = 12, seed: int = 14) -> dict:
    """``count`` seeded random mixes of 3 to 5 shapes at weights 0.3 to 1 (``mix 1`` ...): a held-out set
    never looked at while choosing the settings (the ten of :func:`held_out_expressions` were)."""
    rng = np.random.default_rng(seed)
    out = {}
    for i in range(count):
        k = rng.choice(len(face.expression_names), size=int(rng.integers(3, 6)), replace=False)
        w = np.zeros(len(face.expression_names))
        w[k] = rng.uniform(0.3, 1.0, size=len(k))
        out[f"mix {i + 1}"] = w
    return out


def prior_without(face, weights):
    """The face's shape prior without the shapes (left and right alike) that ``weights`` uses: how the map
    does on motion its prior cannot make."""
    from rtedit.face.shape_prior import ShapePrior
    family = [n[:-2] if n.endswith(("_L", "_R")) else n for n in face.expression_names]
    used = {family[k] for k in np.flatnonzero(weights)}
    keep = [k for k, f in enumerate(family) if f not in used]
    return ShapePrior(face.vertices, face.triangles, face.expression_deltas[keep],
                      region=np.arange(face.narrow_face_vertex_count))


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
