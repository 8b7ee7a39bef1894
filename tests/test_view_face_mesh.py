"""``rtedit view --mesh MESH.obj --markers MAP.json``: the editor draws marker files on the mesh given."""

from __future__ import annotations

import numpy as np

from rtedit.app.face_scene import FaceScene
from rtedit.app.session import Session
from rtedit.cli import main
from rtedit.edit.transfer import TransferSpec
from rtedit.io.obj import read_obj, write_obj


def test_the_editor_draws_markers_on_the_mesh_the_view_gives(gl, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    assert main(["demo", "face", "--out", str(tmp_path / "takes")]) == 0
    takes = tmp_path / "takes"
    ict = read_obj(takes / "face.obj")
    write_obj(tmp_path / "big.obj", 2.0 * ict.vertices, ict.faces)  # another mesh: the same face, twice the size
    for mesh, scale in ((None, 1.0), (str(tmp_path / "big.obj"), 2.0)):
        s = Session(autosave=False)
        s.face_mesh = (mesh, None if mesh is None else str(takes / "markers.json"))
        assert s.open([str(takes / "neutral.c3d"), str(takes / "sad.c3d")])
        s.wait()
        scene = FaceScene(gl, s, None)
        assert scene.active(), s.errors
        np.testing.assert_allclose(scene.rig.vertices, scale * ict.vertices, atol=1e-5)
        if mesh is not None:  # Export writes the face the editor shows: the mesh given
            from pxr import Usd, UsdGeom
            s.apply(s.state.with_settings(transfer=TransferSpec()), record_undo=False)
            s.refresh()
            s.export(str(tmp_path / "face.usda"))
            stage = Usd.Stage.Open(str(tmp_path / "face.usda"))
            got = np.array(UsdGeom.Mesh(stage.GetPrimAtPath("/Root/Face")).GetPointsAttr().Get(0))
            want = scene.rig.deform(s.results.processed)[0]
            assert np.abs(got[:len(want)] - want).max() < 1e-5 * np.ptp(want, axis=0).max()
        s.close()
    capsys.readouterr()
    assert main(["view", "--markers", str(takes / "markers.json"), str(takes / "neutral.c3d")]) == 2
    assert "give --mesh too" in capsys.readouterr().err
