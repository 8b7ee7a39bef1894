"""Expression weights fitted to markers: known weights back from noise-free markers, head motion fitted with
them, the built-in takes' true mesh reproduced, the weights written as CSV."""

from __future__ import annotations

import numpy as np
import pytest

from rtedit.errors import MotionError, OutputPathError
from rtedit.face.expression_fit import ExpressionFitter, bounded_least_squares, write_weights_csv


@pytest.fixture(scope="module")
def face():
    from rtedit.face import load_default_face
    return load_default_face()


@pytest.fixture(scope="module")
def fitter(face):
    from rtedit.face import default_layout
    return ExpressionFitter(face, default_layout().vertices)


def known_weights(n_frames: int, n_shapes: int, seed: int = 0) -> np.ndarray:
    """Weights in 0..1 with many exactly 0 and some exactly 1 (both bounds active)."""
    rng = np.random.default_rng(seed)
    return np.clip(rng.uniform(-0.8, 1.3, size=(n_frames, n_shapes)), 0.0, 1.0)


def test_known_weights_are_recovered_from_noise_free_markers(fitter):
    truth = known_weights(40, len(fitter.names))
    assert (truth == 0).mean() > 0.3 and (truth == 1).mean() > 0.1
    fitted = fitter.fit(fitter.markers(truth))
    assert fitted.shape == truth.shape
    assert np.abs(fitted - truth).max() < 1e-6
    assert ((fitted >= 0) & (fitted <= 1)).all()


def test_a_subset_of_shapes_and_one_frame(face):
    from rtedit.face import default_layout
    names = ("jawOpen", "mouthSmile_L", "mouthSmile_R", "eyeBlink_L", "eyeBlink_R", "browInnerUp_L")
    fitter = ExpressionFitter(face, default_layout().vertices, names)
    w = np.array([0.7, 0.3, 0.3, 1.0, 0.0, 0.5])
    assert np.abs(fitter.fit(fitter.markers(w)[0]) - w).max() < 1e-9
    mesh = fitter.mesh(w)[0]
    assert np.abs(mesh - face.deform(dict(zip(names, w)))).max() < 1e-12
    with pytest.raises(MotionError, match="no expression shape 'smile'"):
        ExpressionFitter(face, default_layout().vertices, ["smile"])


def test_the_head_motion_is_fitted_with_the_weights(fitter):
    from scipy.spatial.transform import Rotation
    truth = known_weights(12, len(fitter.names), seed=1)
    rot = Rotation.from_rotvec(np.radians([[3.0, -2.0, 1.5]]) * np.linspace(-1, 1, 12)[:, None]).as_matrix()
    shift = np.array([0.2, -0.1, 0.3]) * np.linspace(0, 1, 12)[:, None]
    markers = np.einsum("fij,fmj->fmi", rot, fitter.markers(truth)) + shift[:, None]
    fitted, head = fitter.fit(markers, head_motion=True, return_head=True)
    assert np.abs(fitted - truth).max() < 1e-6
    assert np.abs(head[:, :3, :3] - rot).max() < 1e-9 and np.abs(head[:, :3, 3] - shift).max() < 1e-9
    # Without fitting it, the head motion is read as expression.
    assert np.abs(fitter.fit(markers) - truth).max() > 0.1


def test_the_built_in_takes_true_mesh_is_reproduced_within_the_rbf_target(face, fitter):
    """0.3 mm of noise and the head moving: the fitted weights' mesh (with the fitted head motion) is far
    nearer the true mesh than the RBF maps get (at most half the baseline's error, the jaw target)."""
    from rtedit.face import rbf
    from rtedit.face.rig import FaceRig
    from rtedit.synth.face import face_take
    narrow, v, mk = face.narrow_face_vertex_count, face.vertices, fitter.marker_vertices
    base_w = rbf.euclidean_rbf_weights(v[mk], v)
    rig = FaceRig.default()
    for emotion in ("sad", "happy"):
        take = face_take(emotion, duration=1.0, seed=1)
        frames = np.arange(0, take.n_frames, 10)
        markers, truth = take.markers.positions[frames], take.mesh(frames)
        weights, head = fitter.fit(markers, head_motion=True, return_head=True)
        mesh = np.einsum("fij,fvj->fvi", head[:, :3, :3], fitter.mesh(weights)) + head[:, None, :3, 3]

        def error(m):
            return np.linalg.norm(m - truth, axis=2)[:, :narrow].mean()
        fitted = error(mesh)
        baseline = error(v + np.einsum("vm,fmc->fvc", base_w, markers - v[mk]))
        assert fitted <= 0.5 * baseline and fitted <= 0.5 * error(rig.deform(markers)), (emotion, fitted, baseline)


def test_bounded_least_squares_matches_scipys_bvls():
    from scipy.optimize import lsq_linear
    rng = np.random.default_rng(4)
    a = rng.normal(size=(60, 12))
    b = rng.normal(scale=2.0, size=(25, 60))
    ours = bounded_least_squares(a, b)
    theirs = np.array([lsq_linear(a, row, bounds=(0.0, 1.0), method="bvls").x for row in b])
    assert np.abs(ours - theirs).max() < 1e-8
    lo, hi = np.r_[np.zeros(10), -np.inf, -np.inf], np.r_[np.ones(10), np.inf, np.inf]
    ours = bounded_least_squares(a, b, lo, hi)
    theirs = np.array([lsq_linear(a, row, bounds=(lo, hi), method="bvls").x for row in b])
    assert np.abs(ours - theirs).max() < 1e-8


def test_weights_are_written_as_csv_with_a_column_per_shape(tmp_path, fitter):
    weights = known_weights(5, len(fitter.names), seed=2)
    path = tmp_path / "weights.csv"
    write_weights_csv(path, fitter.names, weights, 120.0)
    lines = path.read_text().splitlines()
    assert lines[0] == "frame,time," + ",".join(fitter.names)
    assert "jawOpen" in lines[0].split(",") and len(lines) == 6
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert np.array_equal(table[:, 0], np.arange(5)) and np.allclose(table[:, 1], np.arange(5) / 120.0, atol=1e-6)
    assert np.abs(table[:, 2:] - weights).max() <= 5e-7
    with pytest.raises(OutputPathError, match="exists"):
        write_weights_csv(path, fitter.names, weights, 120.0)
    write_weights_csv(path, fitter.names, weights[:2], 120.0, force=True)
    assert len(path.read_text().splitlines()) == 3
    with pytest.raises(MotionError, match=r"shape \(frames, 3\)"):
        write_weights_csv(tmp_path / "w.csv", ["a", "b", "c"], weights, 120.0)
    with pytest.raises(MotionError, match="column name"):
        write_weights_csv(tmp_path / "w.csv", ["a,b"], weights[:, :1], 120.0)
