"""FaceRig: the built-in face, OBJ meshes with and without a marker map, MediaPipe's mesh cut open; the OBJ reader."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import SHARED_DATA, require
from rtedit.errors import FileFormatError, MeshFileError, MotionError
from rtedit.face.rig import MEDIAPIPE_CONTOURS, FaceRig
from rtedit.io.obj import read_obj

FACE_DATA = SHARED_DATA / "face"


@pytest.fixture(scope="module")
def face():
    from rtedit.face import load_default_face
    return load_default_face()


@pytest.fixture(scope="module")
def ict_obj(tmp_path_factory, face):
    """The built-in face written as OBJ, with its marker map."""
    from rtedit.face import default_layout
    from rtedit.io.obj import write_obj
    folder = tmp_path_factory.mktemp("rig")
    write_obj(folder / "face.obj", face.vertices, face.quads)
    (folder / "markers.json").write_text(default_layout().to_json_text())
    return folder


def test_the_default_rig_gives_the_rest_mesh_and_follows_the_markers(face):
    from rtedit.face import default_layout
    rig = FaceRig.default()
    assert rig is FaceRig.default()  # built once
    assert rig.n_markers == 109 and rig.n_vertices == face.n_vertices and len(rig.openings) == 3
    assert rig.marker_names == default_layout().names
    truth = face.deform(np.stack([face.weight_vector({"jawOpen": a, "eyeBlink_L": a}) for a in (0.0, 0.5, 1.0)]))
    mesh = rig.deform(truth[:, rig.marker_vertices])
    assert mesh.shape == (3, face.n_vertices, 3)
    assert np.abs(mesh[0] - face.vertices).max() < 1e-12
    assert np.allclose(mesh[:, rig.marker_vertices], truth[:, rig.marker_vertices], atol=1e-9)
    assert rig.deform(truth[0, rig.marker_vertices]).shape == (1, face.n_vertices, 3)
    with pytest.raises(MotionError, match=r"\(frames, 109, 3\)"):
        rig.deform(np.zeros((2, 108, 3)))


def test_a_point_motion_is_matched_by_marker_name(face):
    from rtedit.motion.point_motion import PointMotion
    rig = FaceRig.default()
    truth = face.deform(face.weight_vector({"jawOpen": 0.7}))[rig.marker_vertices]
    order = np.random.default_rng(0).permutation(rig.n_markers)
    points = PointMotion(truth[order][None], 120.0, tuple(np.array(rig.marker_names)[order]))
    assert np.allclose(rig.deform(points)[0], rig.deform(truth)[0])


def test_retarget_takes_another_faces_markers_in_mm(face):
    from scipy.spatial.transform import Rotation
    rig = FaceRig.default()
    truth = face.deform(np.stack([face.weight_vector({"jawOpen": a}) for a in (0.0, 1.0)]))[:, rig.marker_vertices]
    rot = Rotation.from_euler("xyz", (5.0, 20.0, -3.0), degrees=True).as_matrix()
    recorded = 11.0 * truth @ rot.T + (40.0, 1200.0, -300.0)  # mm, another pose and a larger face
    mesh = rig.drive(recorded)
    assert np.abs(mesh[0] - face.vertices).max() < 1e-9
    assert np.allclose(mesh[1][rig.marker_vertices], truth[1], atol=1e-9)


def test_an_obj_with_a_marker_map_is_the_default_rig(face, ict_obj):
    """An OBJ holds no expression shapes: its rig is the default's map without the shape prior."""
    rig = FaceRig.from_obj(ict_obj / "face.obj", ict_obj / "markers.json")
    default = FaceRig.default()
    assert rig.marker_names == default.marker_names
    assert np.array_equal(rig.marker_vertices, default.marker_vertices)
    assert np.abs(rig.weights - default.weights).max() > 1e-3  # the default knows the face's shapes
    default = FaceRig(face.vertices, face.quads, default.marker_vertices, marker_names=default.marker_names)
    # The OBJ keeps 6 decimals of each vertex; the surface covariance is solved in single precision.
    assert np.abs(rig.weights - default.weights).max() < 1e-4


def test_an_obj_without_a_map_snaps_the_rest_markers(face, ict_obj):
    from rtedit.motion.point_motion import PointMotion
    default = FaceRig.default()
    rest = default.rest_markers + np.random.default_rng(2).normal(scale=0.005, size=default.rest_markers.shape)
    points = PointMotion(10.0 * rest[None], 120.0, default.marker_names, units="mm")
    rig = FaceRig.from_obj(ict_obj / "face.obj", rest_markers=points, scale=0.1)
    assert rig.marker_names == default.marker_names
    assert (rig.marker_vertices == default.marker_vertices).mean() > 0.95


def test_marker_map_errors_name_the_file(face, ict_obj, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"Chin": 12,\n "Nose": }\n')
    with pytest.raises(FileFormatError, match=r"bad.json:2:10: not JSON"):
        FaceRig.from_obj(ict_obj / "face.obj", bad)
    far = tmp_path / "far.json"
    far.write_text(json.dumps({"A": 1, "B": 2, "C": 3, "D": 99999}))
    with pytest.raises(FileFormatError, match=r"far.json: marker 'D' names vertex 99999, but .* has 11248 vertices"):
        FaceRig.from_obj(ict_obj / "face.obj", far)
    with pytest.raises(MotionError, match="marker map"):
        FaceRig.from_obj(ict_obj / "face.obj")


def test_mediapipes_mesh_is_cut_open_at_mouth_and_eyes():
    obj, regions = FACE_DATA / "mediapipe_canonical_face.obj", FACE_DATA / "mediapipe_regions.json"
    require(obj.is_file() and regions.is_file(), f"MediaPipe's canonical face not found in {FACE_DATA}")
    sheet = read_obj(obj)
    rig = FaceRig.mediapipe(obj, regions)
    assert rig.n_markers == rig.n_vertices == 468
    from rtedit.face import rbf
    assert rbf.find_openings(sheet.vertices, rbf.triangulate(sheet.faces)) == []  # one sheet
    loops = rbf.find_openings(rig.vertices, rbf.triangulate(rig.faces))
    assert sorted(set(l.tolist()) == set(c) for l in loops for c in MEDIAPIPE_CONTOURS.values()).count(True) == 3
    removed = sheet.n_faces - len(rig.faces)
    assert removed == 18 + 14 + 14  # the triangles between the inner lip lines and between the eyelids
    assert np.abs(rig.weights - np.eye(468)).max() < 1e-9  # every vertex is a marker
    # With every fifth landmark as a marker, a jaw-like drop of the markers below the mouth leaves the
    # upper lip in place (measured 0.02 cm on average): the cut mouth is an opening the map knows; the
    # baseline map pulls the upper lip down with them (0.23 cm).
    v, keep = rig.vertices, np.arange(0, 468, 5)
    lip = (v[:, 1] > v[13, 1]) & (v[:, 1] < v[13, 1] + 0.9) & (np.abs(v[:, 0]) < 1.8) & (v[:, 2] > 4)
    upper = np.setdiff1d(np.flatnonzero(lip), keep)
    moved = v[keep].copy()
    moved[v[keep, 1] < v[14, 1] + 0.05] += (0.0, -1.0, 0.0)
    drops = {}
    for method in ("opening-aware", "euclidean"):
        mesh = FaceRig(v, rig.faces, keep, openings=rig.openings, method=method).deform(moved)[0]
        drops[method] = np.abs(mesh[upper, 1] - v[upper, 1]).mean()
    assert len(upper) >= 8 and drops["opening-aware"] < 0.05 < 0.15 < drops["euclidean"], drops


def test_the_obj_reader(tmp_path):
    path = tmp_path / "mesh.obj"
    path.write_text("# a quad and a triangle\nmtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
                    "vt 0 0\nvn 0 0 1\ng part\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -5//1 -4//1 -1//1\n")
    mesh = read_obj(path)
    assert mesh.n_vertices == 5 and mesh.faces == ((0, 1, 2, 3), (0, 1, 4))
    cases = [("v 1 2\n", r":1:6: a vertex needs x, y and z, found 2"),
             ("v 1 x 3\n", r":1:5: expected a number, found 'x'"),
             ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", r":4:7: vertex 7 does not exist"),
             ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 0 2\n", r":4:5: vertex indices count from 1"),
             ("v 0 0 0\nv 1 0 0\nv 0 1 0\nfoo 1\n", r":4:1: unknown OBJ statement 'foo'"),
             ("v 0 0 0\n", r": no faces"),
             ("v 0 0 nan\n", r":1:7: a coordinate must be finite")]
    for text, message in cases:
        path.write_text(text)
        with pytest.raises(MeshFileError, match=message):
            read_obj(path)
