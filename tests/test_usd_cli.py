"""The command line's USD scenes: a model's reconstruction and a project's result with each component
motion beside it (``--components``), and the refusals."""

from __future__ import annotations

import importlib.util
import numpy as np
import pytest

from conftest import require

from rtedit import pipeline
from rtedit.cli import main
from rtedit.edit.operations import Scale
from rtedit.edit.project import Project, load_project, save_project
from rtedit.edit.settings import Decomposition, PostOptions, Preparation, Settings
from rtedit.edit.stack import EditStack
from rtedit.io import load
from rtedit.io.bvh_writer import write_bvh
from rtedit.io.usd_stage import validation_errors
from rtedit.motion.kinematics import height, positions
from rtedit.synth import generate

@pytest.fixture(autouse=True)
def _usd_core():
    require(importlib.util.find_spec("pxr") is not None, 'usd-core is not installed (pip install -e ".[usd]")')


def _figures(path) -> dict:
    """Every figure of a stage: its joint positions per frame in the stage's world (offsets applied)."""
    from pxr import Usd, UsdGeom, UsdSkel
    stage = Usd.Stage.Open(str(path))
    cache = UsdSkel.Cache()
    out = {}
    for root in stage.GetDefaultPrim().GetChildren():
        skel = UsdSkel.Skeleton(stage.GetPrimAtPath(root.GetPath().AppendChild("Skeleton")))
        query = cache.GetSkelQuery(skel)
        frames = query.GetAnimQuery().GetJointTransformTimeSamples()
        out[root.GetName()] = np.array([np.array(query.ComputeJointWorldTransforms(
            UsdGeom.XformCache(Usd.TimeCode(f))))[:, 3, :3] for f in frames])
    return out


@pytest.fixture(scope="module")
def clips(tmp_path_factory):
    folder = tmp_path_factory.mktemp("clips")
    paths = []
    for style in ("walk", "sneak"):
        write_bvh(generate(style, cycles=1), folder / f"{style}.bvh")
        paths.append(str(folder / f"{style}.bvh"))
    return paths


def test_decompose_writes_the_reconstruction_and_each_component_side_by_side(clips, tmp_path):
    from rtedit.decompose.ica import MotionICA
    from rtedit.decompose.prepare import join
    out = tmp_path / "model.usdc"
    assert main(["decompose", *clips, "-k", "3", "--seed", "0", "-o", str(out), "--components"]) == 0
    figures = _figures(out)
    assert list(figures) == ["Result", "C1", "C2", "C3"]
    model = MotionICA(3, random_state=0).fit(join([load(p) for p in clips]))
    h = height(load(clips[0]))
    for k in range(3):
        want = positions(model.component_motion(k))
        got = figures[f"C{k + 1}"]
        shift = got[0, 0] - want[0, 0]
        assert shift[0] > 0 and np.allclose(shift[1:], 0, atol=1e-6 * h)  # its own place along X
        assert np.abs(got - shift - want).max() < 1e-5 * h, f"component {k + 1}"
    assert validation_errors(out) == []


def test_apply_writes_the_edited_result_and_its_components(clips, tmp_path):
    settings = Settings(prepare=Preparation(facing="none"), decomposition=Decomposition(3, seed=1),
                        post=PostOptions(filter=False, bone_lengths=False, foot_ik=False))
    project = tmp_path / "p.json"
    save_project(Project(clips, settings, EditStack([Scale(1, 2.0, None, fade=0.0)])), project)
    out = tmp_path / "edited.usda"
    assert main(["apply", str(project), "-o", str(out), "--components"]) == 0
    outcome = pipeline.run_project(load_project(project))
    figures = _figures(out)
    assert list(figures) == ["Result", "C1", "C2", "C3"]
    h = height(outcome.result)
    assert np.abs(figures["Result"] - positions(outcome.result)).max() < 1e-5 * h
    edited = outcome.model.data_.decode(outcome.model.component_matrix([1], outcome.edited.sources))
    got = figures["C2"]
    assert np.abs(got - (got[0, 0] - positions(edited)[0, 0]) - positions(edited)).max() < 1e-5 * h
    assert load(out).n_frames == outcome.result.n_frames  # rtedit reads the result back


def test_components_without_a_usd_output_is_refused_before_any_work(clips, tmp_path, capsys):
    assert main(["decompose", *clips, "-k", "3", "-o", str(tmp_path / "m.npz"), "--components"]) == 1
    assert "--components writes the component motions" in capsys.readouterr().err
    assert not (tmp_path / "m.npz").exists()


@pytest.fixture(scope="module")
def face_takes(tmp_path_factory):
    from rtedit.io import save
    from rtedit.synth import face_take
    folder = tmp_path_factory.mktemp("faces")
    paths = []
    for emotion in ("neutral", "sad"):
        save(face_take(emotion, duration=1.0, seed=4).markers, folder / f"{emotion}.npz")
        paths.append(str(folder / f"{emotion}.npz"))
    return paths


def test_a_face_result_is_the_face_mesh_the_markers_drive(face_takes, tmp_path):
    from rtedit.face.rig import FaceRig
    out, markers = tmp_path / "sad.usdc", tmp_path / "sad_markers.npz"
    for path in (out, markers):
        assert main(["edit", face_takes[1], "-k", "4", "--scale", "1:1.5", "-o", str(path)]) == 0
    from pxr import Usd, UsdGeom
    rig = FaceRig.default()
    written = load(markers)
    want = rig.deform(written)
    stage = Usd.Stage.Open(str(out))
    points = UsdGeom.Mesh(stage.GetPrimAtPath("/Root/Face")).GetPointsAttr()
    mesh = np.array([np.array(points.Get(f)) for f in range(want.shape[0])])
    assert points.GetNumTimeSamples() == want.shape[0] and mesh.shape[1] > rig.n_vertices  # the head's parts
    size = np.ptp(want.reshape(-1, 3), axis=0).max()
    assert np.abs(mesh[:, :rig.n_vertices] - want).max() < 1e-6 * size
    back = load(out)  # rtedit reads the markers back: what the face was made from
    assert back.names == written.names and np.nanmax(np.abs(back.positions - written.positions)) < 1e-6 * size
    assert validation_errors(out) == []


def test_the_editors_export_of_a_face_is_the_face_mesh(face_takes, tmp_path, monkeypatch):
    """The editor's Export writes a face result as the command line does: the mesh, not marker points."""
    from pxr import Usd, UsdGeom

    from rtedit.app.session import Session
    from rtedit.edit.transfer import TransferSpec
    from rtedit.face.rig import FaceRig
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    s = Session(autosave=False)
    assert s.open_files(face_takes)
    s.wait()
    s.apply(s.state.with_settings(transfer=TransferSpec()), record_undo=False)
    s.refresh()
    s.export(str(tmp_path / "result.usda"))
    stage = Usd.Stage.Open(str(tmp_path / "result.usda"))
    face = UsdGeom.Mesh(stage.GetPrimAtPath("/Root/Face"))
    want = FaceRig.default().deform(s.results.processed)
    got = np.array(face.GetPointsAttr().Get(7))[:want.shape[1]]
    assert np.abs(got - want[7]).max() < 1e-6 * np.ptp(want.reshape(-1, 3), axis=0).max()
    assert validation_errors(tmp_path / "result.usda") == []
    s.close()


def test_face_components_are_blend_shapes_weighted_by_the_sources(face_takes, tmp_path):
    from pxr import Usd, UsdSkel

    from rtedit.decompose.ica import MotionICA
    from rtedit.decompose.marker_takes import join_takes
    from rtedit.face.rig import FaceRig
    out = tmp_path / "face_model.usda"
    assert main(["decompose", *face_takes, "-k", "4", "--seed", "0", "-o", str(out), "--components"]) == 0
    stage = Usd.Stage.Open(str(out))
    face = stage.GetPrimAtPath("/Root/Face")
    assert list(UsdSkel.BindingAPI(face).GetBlendShapesAttr().Get()) == ["C1", "C2", "C3", "C4"]
    model = MotionICA(4, random_state=0).fit(join_takes([load(p) for p in face_takes]))
    weights = UsdSkel.Animation(stage.GetPrimAtPath("/Root/Skeleton/Animation")).GetBlendShapeWeightsAttr()
    w = np.array([weights.Get(f) for f in range(model.data_.n_frames)])
    assert w.min() == 0 and w.max() == 1  # each shape's weight runs over 0..1, the sliders' range
    lo, hi = np.array([face.GetChild(f"C{i + 1}").GetCustomDataByKey("rtedit:componentRange") for i in range(4)]).T
    assert np.abs(lo + w * (hi - lo) - model.sources_).max() < 1e-6 * np.abs(model.sources_).max()  # u_i(t)
    rig = FaceRig.default()
    names = model.data_.reference.names
    order = [names.index(n) for n in rig.marker_names]
    recon = model.reconstruction().reshape(model.data_.n_frames, -1, 3)[:, order]  # in the head's frame
    want = rig.map.apply(recon)
    got = load(out).positions[:, :rig.n_vertices]
    assert got.shape == want.shape and np.abs(got - want).max() < 1e-5 * np.ptp(want.reshape(-1, 3), axis=0).max()
    assert validation_errors(out) == []
