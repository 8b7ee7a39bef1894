"""Project files save and restore the exact same result."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rtedit.edit import EditStack, Scale, Translate
from rtedit.edit.project import Project, ProjectError, build, load_project, save_project
from rtedit.edit.transfer import TransferSpec
from rtedit.io.bvh_writer import write_bvh
from rtedit.synth import generate


@pytest.fixture()
def inputs(tmp_path):
    paths = []
    for style in ("walk", "sneak"):
        p = tmp_path / "in" / f"{style}.bvh"
        p.parent.mkdir(exist_ok=True)
        write_bvh(generate(style), p)
        paths.append(str(p))
    return paths


def test_replay_gives_the_identical_motion(inputs, tmp_path):
    project = Project(inputs, decomposition={"n_components": 4, "representation": "points", "seed": 1},
                      edits=EditStack([Scale(1, 2.0, (10, 80)), Translate(0, 0.5)]))
    path = tmp_path / "proj" / "p.json"
    path.parent.mkdir()
    save_project(project, path)
    saved = json.loads(path.read_text())
    assert saved["schema"] == "rtedit-project/1" and saved["inputs"][0]["path"].startswith("../in/")
    first = build(project)[2]
    again = build(load_project(path))[2]
    np.testing.assert_array_equal(first.rotations, again.rotations)
    np.testing.assert_array_equal(first.translations, again.translations)


def test_transfer_project(inputs, tmp_path):
    project = Project(inputs, decomposition={"n_components": 5, "representation": "points", "seed": 0},
                      transfer=TransferSpec())
    path = tmp_path / "t.json"
    save_project(project, path)
    a, b = build(project)[2], build(load_project(path))[2]
    np.testing.assert_array_equal(a.rotations, b.rotations)


def test_changed_input_is_reported(inputs, tmp_path):
    path = tmp_path / "p.json"
    save_project(Project(inputs), path)
    with open(inputs[1], "a") as f:
        f.write("\n")
    with pytest.raises(ProjectError, match="changed since the project was saved"):
        load_project(path)


def test_malformed_project(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{"schema": "rtedit-project/1", "inputs": [')
    with pytest.raises(ProjectError, match=r"bad.json:1:\d+: not valid JSON"):
        load_project(path)
    path.write_text('{"schema": "other"}')
    with pytest.raises(ProjectError, match="not an rtedit project"):
        load_project(path)


def test_the_editor_session_opens_a_project_file_as_a_project(tmp_path, monkeypatch):
    from rtedit.app.session import Session
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    paths = []
    for style in ("walk", "sneak"):
        write_bvh(generate(style), tmp_path / f"{style}.bvh")
        paths.append(str(tmp_path / f"{style}.bvh"))
    first = Session(autosave=False)
    assert first.open(paths)
    first.wait()
    first.set_weight(2, 0.25)
    first.save_project(str(tmp_path / "p.json"))
    first.close()
    second = Session(autosave=False)
    assert second.open([str(tmp_path / "p.json")])
    second.wait()
    assert second.paths == [str(tmp_path / "walk.bvh"), str(tmp_path / "sneak.bvh")]
    assert second.state.weights[2] == 0.25 and second.names == ["walk", "sneak"]
    assert not second.open([str(tmp_path / "missing.json")]) and second.state.weights[2] == 0.25
    second.close()
