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
