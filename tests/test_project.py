"""Project files save and restore the exact same result, and that result is the edit's."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rtedit import pipeline
from rtedit.decompose import MotionICA
from rtedit.decompose.prepare import join
from rtedit.edit import EditStack, Scale, Translate
from rtedit.edit.postprocess import PostOptions
from rtedit.edit.project import Project, ProjectError, load_project, save_project
from rtedit.edit.settings import Decomposition, Preparation, Settings
from rtedit.edit.transfer import TransferSpec
from rtedit.io import load
from rtedit.io.bvh_writer import write_bvh
from rtedit.motion import representations
from rtedit.motion.kinematics import positions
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


def test_replay_gives_the_edited_motion_computed_by_hand(inputs, tmp_path):
    settings = Settings(prepare=Preparation(facing="none"), decomposition=Decomposition(4, seed=1),
                        post=PostOptions(filter=False, bone_lengths=False, foot_ik=False))
    records = [Scale(1, 3.0, (10, 80), fade=0.0), Translate(0, 1.5)]
    path = tmp_path / "proj" / "p.json"
    path.parent.mkdir()
    save_project(Project(inputs, settings, EditStack(records)), path)
    saved = json.loads(path.read_text())
    assert saved["schema"] == "rtedit-project/2" and saved["inputs"][0]["path"].startswith("../in/")
    outcome = pipeline.run_project(load_project(path))

    # The same edit by hand: u'[10:80, 1] = 3 u, u'[:, 0] += 1.5 (unit-variance sources), x' = x + (u' - u) A^T.
    data = [load(p) for p in inputs]
    model = MotionICA(4, random_state=1).fit(join(data, facing="none"))
    u = model.sources_.copy()
    u[10:80, 1] *= 3.0
    u[:, 0] += 1.5
    x = model.data_.x + (u - model.sources_) @ model.mixing_.T
    np.testing.assert_allclose(outcome.edited.x, x, atol=1e-9)
    a0, a1 = model.data_.frame_ranges[0]
    expected = representations.Points().global_positions(x[a0:a1], model.data_.clips[0].motion)
    got = positions(outcome.result)
    unedited = positions(data[0])
    # Fitting rotations cannot follow edited bone lengths exactly; the edit itself is many times larger.
    assert np.abs(got - expected).mean() < 0.35 * np.abs(unedited - expected).mean()


def test_transfer_project_replays_identically(inputs, tmp_path):
    settings = Settings(transfer=TransferSpec(amount=0.6), post=PostOptions(cutoff=4.0))
    path = tmp_path / "t.json"
    save_project(Project(inputs, settings), path)
    assert load_project(path).settings == settings
    a = pipeline.run(inputs, settings).result
    b = pipeline.run_project(load_project(path)).result
    np.testing.assert_array_equal(a.rotations, b.rotations)
    lam1 = pipeline.run(inputs, Settings(transfer=TransferSpec())).result
    assert not np.allclose(a.rotations, lam1.rotations)


def test_a_first_schema_project_still_opens(inputs, tmp_path):
    from rtedit.io.input_hash import input_sha256 as sha256
    path = tmp_path / "old.json"
    path.write_text(json.dumps({
        "schema": "rtedit-project/1",
        "inputs": [{"path": p, "sha256": sha256(p), "frames": None} for p in inputs],
        "decomposition": {"n_components": 4, "representation": "points", "seed": 2, "facing": "clip"},
        "edits": [], "transfer": {"amount": 0.5, "post": {"foot_ik": True}, "pure": True}, "pure": False}))
    s = load_project(path).settings
    assert (s.decomposition.n_components, s.decomposition.seed, s.prepare.facing) == (4, 2, "clip")
    assert s.transfer.amount == 0.5 and s.post.foot_ik and s.pure


def test_changed_input_is_reported(inputs, tmp_path):
    path = tmp_path / "p.json"
    save_project(Project(inputs), path)
    with open(inputs[1], "a") as f:
        f.write("\n")
    with pytest.raises(ProjectError, match="changed since the project was saved"):
        load_project(path)


def test_malformed_project(tmp_path, inputs):
    path = tmp_path / "bad.json"
    path.write_text('{"schema": "rtedit-project/2", "inputs": [')
    with pytest.raises(ProjectError, match=r"bad.json:1:\d+: not valid JSON"):
        load_project(path)
    path.write_text('{"schema": "other"}')
    with pytest.raises(ProjectError, match="not an rtedit project"):
        load_project(path)
    save_project(Project(inputs), path, force=True)
    d = json.loads(path.read_text())
    d["settings"]["decomposition"]["n_components"] = "five"
    path.write_text(json.dumps(d))
    with pytest.raises(ProjectError, match=r"decomposition.n_components must be int, not 'five'"):
        load_project(path)
    d["settings"]["decomposition"] = {"n_components": 5, "speed": 2}
    path.write_text(json.dumps(d))
    with pytest.raises(ProjectError, match=r"decomposition: unknown setting 'speed'"):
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


def test_a_project_of_a_ply_sequence_keeps_every_frames_hash(tmp_path):
    from rtedit.io.ply_files import write_ply_sequence
    from rtedit.synth.explosion import explosion
    write_ply_sequence(explosion(200, frames=6), str(tmp_path / "e.####.ply"))
    project = Project([str(tmp_path / "e.####.ply")], Settings(), EditStack([Scale(0, 1.5, anchor=0)]))
    save_project(project, tmp_path / "p.json")
    again = load_project(tmp_path / "p.json")
    assert again.inputs == [str(tmp_path / "e.####.ply")] and again.edits.records == project.edits.records
    frame = tmp_path / "e.0004.ply"
    data = frame.read_bytes()
    frame.write_bytes(data[:-1] + bytes([data[-1] ^ 1]))  # one bit of one particle's value in one frame
    with pytest.raises(ProjectError, match="changed since the project was saved"):
        load_project(tmp_path / "p.json")
    frame.unlink()
    with pytest.raises(ProjectError, match="cannot be read: .*frame.s. 4 are missing"):
        load_project(tmp_path / "p.json")
