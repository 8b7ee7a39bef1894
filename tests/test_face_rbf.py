"""The marker-to-mesh map on the built-in ICT face, against the true mesh of known expressions.

Every figure is measured beside the baseline map (linear-kernel RBF with a
degree-1 polynomial, scipy's ``RBFInterpolator(kernel='linear', degree=1)``)
computed in the same test, over the narrow face area (the first 6,706
vertices), for three kinds of marker layout: rtedit's own 109 markers, 109
markers by farthest-point sampling of the narrow face area, and the 68
Multi-PIE landmarks. Three maps: the baseline, the opening-aware map, and the
opening-aware map with the face's own expression shapes as a prior (the map
for the built-in face), the last also on ten held-out expressions, twelve
seeded random mixes of shapes, and motion its prior cannot make (the
expression's shapes taken out of it).
"""

from __future__ import annotations

import numpy as np
import pytest

from rtedit.analysis.face_map_truth import ISSUE_EXPRESSIONS, held_out_expressions, lip_ratio, map_errors, \
    marker_layouts, prior_without, random_expressions, truth_expressions
from rtedit.errors import MotionError
from rtedit.face import rbf
from rtedit.face.shape_prior import ShapePrior

MAPS = ("baseline", "opening-aware", "with shapes")

# Farthest-point layouts from these start vertices: 0 has no marker on the upper eyelids, 3000 has.
FPS_STARTS = (0, 3000)


@pytest.fixture(scope="module")
def face():
    from rtedit.face import load_default_face
    return load_default_face()


@pytest.fixture(scope="module")
def model(face):
    return rbf.SurfaceModel(face.vertices, face.quads)


@pytest.fixture(scope="module")
def prior(face):
    return ShapePrior.of_face(face)


@pytest.fixture(scope="module")
def layouts(face):
    return marker_layouts(face, FPS_STARTS)


@pytest.fixture(scope="module")
def maps(face, model, prior, layouts):
    v = face.vertices
    return {name: (rbf.euclidean_rbf_weights(v[mk], v), rbf.opening_aware_weights(v, face.quads, mk, model=model),
                   rbf.opening_aware_weights(v, face.quads, mk, model=model, prior=prior))
            for name, mk in layouts.items()}


@pytest.fixture(scope="module")
def errors(face, layouts, maps):
    """Mean per-vertex error (cm) of each map, per layout and expression: narrow area, beyond."""
    out, expressions = {}, {**truth_expressions(face), **held_out_expressions(face), **random_expressions(face)}
    for lay, mk in layouts.items():
        found = map_errors(face, mk, dict(zip(MAPS, maps[lay])), expressions)
        out.update({(lay, name, which): e[:2] for (name, which), e in found.items()})
    return out


def ratio(errors, lay, name, part=0, which="opening-aware"):
    return errors[lay, name, which][part] / errors[lay, name, "baseline"][part]


def table(errors, layouts, names, which="opening-aware") -> str:
    rows = [f"{lay:>24}: " + ", ".join(f"{n} {ratio(errors, lay, n, which=which):.2f}" for n in names)
            for lay in layouts]
    return "\n".join(rows)


# --------------------------------------------------------------------------- exactness

def test_both_maps_are_exact_at_the_markers_and_give_the_rest_mesh(face, layouts, maps):
    v = face.vertices
    for lay, mk in layouts.items():
        for w in maps[lay]:
            assert np.abs(w[mk] - np.eye(len(mk))).max() < 1e-9, lay
            assert np.abs(v + w @ (v[mk] - v[mk]) - v).max() == 0.0
            # A marker moved alone moves its own vertex by exactly as much.
            x = v[mk].copy()
            x[5] += (0.3, -0.2, 0.1)
            assert np.allclose((v + w @ (x - v[mk]))[mk], x, atol=1e-9)


def test_rigid_and_affine_marker_motion_moves_the_mesh_exactly(face, layouts, maps):
    from scipy.spatial.transform import Rotation
    v = face.vertices
    rot = Rotation.from_euler("xyz", (9.0, -14.0, 5.0), degrees=True).as_matrix()
    affine = rot @ np.array([[1.1, 0.05, 0.0], [0.0, 0.93, 0.08], [0.02, 0.0, 1.04]])
    for lay, mk in layouts.items():
        for w in maps[lay]:
            for a, t in ((rot, np.array([1.5, -2.0, 0.7])), (affine, np.array([-0.4, 0.3, 2.0]))):
                moved = v @ a.T + t
                out = v + w @ (moved[mk] - v[mk])
                assert np.abs(out - moved).max() < 1e-6, lay


def test_the_baseline_is_scipys_linear_rbf_with_degree_one(face, layouts):
    from scipy.interpolate import RBFInterpolator
    v = face.vertices
    mk = layouts["built-in"]
    rng = np.random.default_rng(1)
    values = rng.normal(size=(len(mk), 3))
    points = v[rng.choice(len(v), 500, replace=False)]
    ours = rbf.euclidean_rbf_weights(v[mk], points) @ values
    theirs = RBFInterpolator(v[mk], values, kernel="linear", degree=1)(points)
    assert np.abs(ours - theirs).max() < 1e-8


def test_the_openings_are_the_mouth_and_the_two_eyes(model, face):
    widths = sorted(model.widths)
    assert len(model.openings) == 3
    assert widths[0] == pytest.approx(widths[1], rel=1e-6) and 2.0 < widths[0] < 3.0   # eyes
    assert 4.0 < widths[2] < 5.5                                                      # mouth
    lip_landmarks = face.landmarks_multipie68[48:68]
    assert (model.blend[lip_landmarks] == 1.0).all()
    assert (model.blend[face.narrow_face_vertex_count:] < 1.0).all()


def test_markers_on_one_vertex_and_flat_marker_sets_are_refused(face, model):
    v = face.vertices
    with pytest.raises(MotionError, match="same vertex"):
        rbf.opening_aware_weights(v, face.quads, np.array([1, 2, 3, 4, 2]), model=model)
    flat = np.flatnonzero(np.abs(v[:, 2] - 5.0) < 0.02)[:8]
    flat_v = v.copy()
    flat_v[:, 2] = 5.0
    with pytest.raises(MotionError, match="plane"):
        rbf.euclidean_rbf_weights(flat_v[flat], flat_v)


# --------------------------------------------------------------------------- against the true mesh

def test_a_jaw_opening_halves_the_baseline_error_with_the_built_in_and_farthest_point_markers(errors, layouts):
    for lay in layouts:
        if lay.startswith("farthest") or lay == "built-in":  # the built-in layout has markers under the chin
            assert ratio(errors, lay, "jaw open") <= 0.5, table(errors, layouts, ["jaw open"])


def test_every_layout_beats_the_baseline_on_average_and_under_a_jaw_opening(errors, layouts, face):
    """What the map reaches on every layout: measured 0.59 (jaw, the 68 landmarks), 0.45 (jaw, built-in),
    0.32-0.40 (jaw, farthest-point), 0.68-0.81 on average over the eight expressions."""
    names = list(truth_expressions(face))
    for lay in layouts:
        assert ratio(errors, lay, "jaw open") <= 0.62, table(errors, layouts, names)
        assert np.mean([ratio(errors, lay, n) for n in names]) <= 0.84, table(errors, layouts, names)
        assert np.mean([ratio(errors, lay, n) for n in names[:4]]) <= 0.84, table(errors, layouts, names)


def test_with_the_faces_shapes_every_layout_reaches_the_issues_targets(errors, layouts, face):
    """Jaw opening at most 0.5 of the baseline's error; the issue's four expressions, all eight, ten held-out
    ones and twelve random mixes (never looked at while choosing the settings) at most 0.6 on average
    (measured 0.08-0.30, 0.34-0.45, 0.32-0.43, 0.39-0.59, 0.39-0.56)."""
    names, held, mixes = list(truth_expressions(face)), list(held_out_expressions(face)), list(random_expressions(face))
    for lay in layouts:
        shown = table(errors, layouts, names + held + mixes, "with shapes")
        assert ratio(errors, lay, "jaw open", which="with shapes") <= 0.5, shown
        for group in (names[:4], names, held, mixes):
            assert np.mean([ratio(errors, lay, n, which="with shapes") for n in group]) <= 0.6, (lay, group, shown)


def test_motion_the_shapes_cannot_make_is_left_to_the_opening_aware_map(face, model, layouts):
    """With the expression's own shapes taken out of the prior (the issue's four and a blink), the map still
    does better than the opening-aware map alone (measured 0.68 on average on the built-in layout, where that
    map makes 0.74; 0.78 against 0.84 with the 68 landmarks), though far from the 0.3-0.45 with them: most of
    the prior's gain is where the motion is one it can make. The worst is a blink without the blink shapes
    on the 68 landmarks, 1.02 of the baseline's error (the opening-aware map alone: 0.97)."""
    v = face.vertices
    expressions = truth_expressions(face)
    for lay in ("built-in", "landmarks 68"):
        mk = layouts[lay]
        base = rbf.euclidean_rbf_weights(v[mk], v)
        found = []
        for name in (*ISSUE_EXPRESSIONS, "blink"):
            w = rbf.opening_aware_weights(v, face.quads, mk, model=model, prior=prior_without(face, expressions[name]))
            e = map_errors(face, mk, {"baseline": base, "held out": w}, {name: expressions[name]})
            found.append(e[name, "held out"][0] / e[name, "baseline"][0])
        assert max(found) <= 1.05 and np.mean(found) <= 0.8, (lay, np.round(found, 2))


def test_beyond_the_markers_no_worse_than_the_baseline(errors, layouts, face):
    for lay in layouts:
        for name in {**truth_expressions(face), **held_out_expressions(face)}:
            for which in MAPS[1:]:
                assert ratio(errors, lay, name, part=1, which=which) <= 1.0 + 1e-9, (lay, name, which)


# --------------------------------------------------------------------------- not glued

def test_under_a_jaw_opening_the_upper_lip_stays(face, layouts, maps):
    """The upper lip moves at most 20 % as much as the lower lip (the true shape: about 10 %); the
    baseline glues them where no marker is on the lips."""
    truth = face.deform({"jawOpen": 1.0})
    v = face.vertices
    assert 0.08 < lip_ratio(face, truth) < 0.13
    for lay, mk in layouts.items():
        base, *ours = (lip_ratio(face, v + w @ (truth[mk] - v[mk])) for w in maps[lay])
        assert max(ours) <= 0.2, (lay, ours)
        if lay.startswith("farthest"):
            assert base > 0.3, (lay, base)


def test_under_a_blink_the_lower_eyelid_is_not_dragged(face, model, layouts, maps):
    """The vertices along the lower lid's rim (within 3 mm, markers left out) move at most 1.2 times as
    much as they truly do, where the upper lid carries markers; the baseline drags them along (1.55 times
    with the farthest-point markers)."""
    from scipy.spatial import cKDTree
    v = face.vertices
    truth = face.deform({"eyeBlink_L": 1.0, "eyeBlink_R": 1.0})
    eyes = [o for o, w in zip(model.openings, model.widths) if w < 3.0]
    lower = []
    for loop in eyes:
        p = v[loop]
        i, j = sorted(np.unravel_index(np.linalg.norm(p[:, None] - p[None], axis=2).argmax(), (len(p),) * 2))
        a, b = loop[i + 1:j], np.concatenate([loop[j + 1:], loop[:i]])
        low, up = (a, b) if v[a, 1].mean() < v[b, 1].mean() else (b, a)
        d_low, d_up = cKDTree(v[low]).query(v)[0], cKDTree(v[up]).query(v)[0]
        lower.append(np.flatnonzero((d_low < 0.3) & (d_low < d_up)))
    lower = np.concatenate(lower)
    true_motion = np.linalg.norm(truth[lower] - v[lower], axis=1).mean()
    for lay in ("built-in", "landmarks 68", "farthest-point from 3000"):
        mk = layouts[lay]
        ring = np.setdiff1d(lower, mk)
        base, *ours = (np.linalg.norm((w @ (truth[mk] - v[mk]))[ring], axis=1).mean() for w in maps[lay])
        assert max(ours) <= 1.2 * true_motion, (lay, ours, true_motion)
    assert base > 1.5 * true_motion  # the farthest-point layout, last in the loop


# --------------------------------------------------------------------------- snapping

def test_markers_off_the_vertices_are_snapped_after_a_procrustes_alignment(face, layouts):
    from scipy.spatial.transform import Rotation
    from rtedit.face.layout import vertex_normals
    v = face.vertices
    mk = layouts["built-in"]
    rng = np.random.default_rng(3)
    rot = Rotation.from_euler("xyz", (8.0, -12.0, 5.0), degrees=True).as_matrix()
    # In mm, turned, moved, 2 % larger, 0.2 mm of noise: the markers of another session.
    rest = 10.2 * (v[mk] + rng.normal(scale=0.02, size=(len(mk), 3))) @ rot.T + (12.0, -40.0, 1500.0)
    anchors = {i: int(mk[i]) for i in range(0, len(mk), 9)}
    snap = rbf.snap_markers(rest, v, anchors=anchors, normals=vertex_normals(v, face.quads))
    assert snap.scale == pytest.approx(1 / 10.2, rel=0.01)
    assert (snap.vertices == mk).mean() >= 0.9  # the others on a neighbour, in the dense lip and lid rims
    assert np.linalg.norm(v[snap.vertices] - v[mk], axis=1).max() < 0.15
    assert len(set(snap.vertices.tolist())) == len(mk)
    # Already in the mesh's frame (scale only): the nearest vertices.
    snap = rbf.snap_markers(rest_in_cm := v[mk] + (0.01, 0.0, 0.0), v)
    assert (snap.vertices == mk).all() and snap.scale == 1.0 and rest_in_cm.shape == (len(mk), 3)


def test_marker_map_applies_the_weights_over_frames(face, layouts, maps):
    mk = layouts["built-in"]
    m = rbf.MarkerMap(maps["built-in"][1], face.vertices, mk)
    truth = face.deform(np.stack([face.weight_vector({"jawOpen": a}) for a in (0.0, 0.5, 1.0)]))
    out = m.apply(truth[:, mk])
    assert out.shape == (3, face.n_vertices, 3)
    assert np.abs(out[0] - face.vertices).max() < 1e-12
    assert np.allclose(out[:, mk], truth[:, mk], atol=1e-9)
    with pytest.raises(MotionError, match="shape"):
        m.apply(truth[:, mk[:-1]])
    bad = truth[:, mk].copy()
    bad[1, 3, 0] = np.nan
    with pytest.raises(MotionError, match="finite"):
        m.apply(bad)
