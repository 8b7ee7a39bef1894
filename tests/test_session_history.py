"""The editor's one undo history: opening, re-decomposing and swapping are undone like edits."""

from __future__ import annotations

from rtedit.app.session import Session
from rtedit.edit.settings import Decomposition
from rtedit.io import save
from rtedit.synth import generate


def _files(tmp_path):
    paths = []
    for style in ("walk", "sneak", "run"):
        paths.append(str(tmp_path / f"{style}.bvh"))
        save(generate(style), paths[-1])
    return paths


def test_open_redecompose_and_swap_are_undone(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    walk, sneak, run = _files(tmp_path)
    s = Session(autosave=False)
    assert s.open_files([walk, sneak])
    s.wait()
    first_model = s.results.model
    s.set_weight(1, 0.5)
    s.redecompose(Decomposition(n_components=3, seed=4))
    s.wait()
    assert s.results.model.n_components_ == 3 and s.state.weights == (1.0, 1.0, 1.0)
    assert s.undo()
    assert s.results.model is first_model, "the model fitted for the earlier state is kept, not fitted again"
    assert s.state.weights[1] == 0.5 and s.settings.decomposition.n_components == 5
    s.swap_inputs()
    s.wait()
    assert s.names == ["sneak", "walk"]
    assert s.undo() and s.names == ["walk", "sneak"]
    assert s.open_files([run])
    s.wait()
    assert s.names == ["run"]
    assert s.undo() and s.names == ["walk", "sneak"] and s.state.weights[1] == 0.5
    s.wait()
    assert s.processed_is_current
    assert s.redo() and s.names == ["run"]
    s.close()


def test_the_processed_result_of_a_face_or_particle_transfer_is_the_transfer(tmp_path, monkeypatch):
    """The session's processed result (what Export writes) equals the pipeline's transfer for marker takes and
    joined explosions as for skeletons (it dropped the transfer for models whose joined data are not clips)."""
    import numpy as np

    from rtedit import pipeline
    from rtedit.edit.settings import Settings
    from rtedit.edit.transfer import TransferSpec
    from rtedit.synth.explosion import explosion
    from rtedit.synth.face import face_take
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    pairs = {"faces": [face_take(e, duration=2.0).markers for e in ("neutral", "sad")],
             "particles": [explosion(800, frames=40, buoyancy=b) for b in (120.0, 220.0)]}
    for kind, inputs in pairs.items():
        s = Session(autosave=False)
        s.open_motions(inputs, ["a", "b"])
        s.wait()
        s.apply(s.state.with_settings(transfer=TransferSpec()), record_undo=False)
        s.refresh()
        s.wait()
        expected = pipeline.produce(s.results.model, [], s.state.settings, inputs).result
        assert np.abs(expected.positions - inputs[0].positions).max() > 1e-3, kind  # the transfer moves A
        np.testing.assert_allclose(s.results.processed.positions, expected.positions, atol=1e-9, err_msg=kind)
        s.close()
