"""decompose, transfer, edit, apply and analyze from the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import clip_path
from rtedit.cli import main
from rtedit.io.bvh_reader import read_bvh
from rtedit.io.bvh_writer import write_bvh
from rtedit.motion import quaternion as quat
from rtedit.synth import generate


@pytest.fixture()
def gaits(tmp_path):
    paths = {}
    for style in ("walk", "sneak"):
        paths[style] = str(tmp_path / f"{style}.bvh")
        write_bvh(generate(style), paths[style])
    return paths


def _json(capsys):
    return json.loads(capsys.readouterr().out)


def test_decompose_json(gaits, capsys, tmp_path):
    assert main(["decompose", gaits["walk"], gaits["sneak"], "-k", "4", "-o", str(tmp_path / "m.npz"), "--json"]) == 0
    s = _json(capsys)
    assert s["n_components"] == 4 and len(s["explained_variance"]) == 4 and len(s["style_scores"]) == 4
    assert s["frame_ranges"][0][0] == 0 and isinstance(s["converged"], bool) and s["n_iter"] >= 1
    assert main(["decompose", gaits["walk"], "--variance", "0.9", "--json"]) == 0
    assert "style_scores" not in _json(capsys)


def test_transfer_json_and_output(mocap, tmp_path, capsys):
    base, style = clip_path(mocap, "xia/neutral_01_000.bvh"), clip_path(mocap, "xia/depressed_13_000.bvh")
    out = tmp_path / "out.bvh"
    assert main(["transfer", str(base), str(style), "-o", str(out), "--json", "--foot-ik"]) == 0
    s = _json(capsys)
    assert s["components"] and len(s["style_scores"]) == 5
    assert s["foot_slide_after"]["cm_per_s"] < s["foot_slide_before"]["cm_per_s"]
    assert s["bone_length_error_after"] < 1e-6
    written = read_bvh(out)
    assert written.n_frames == read_bvh(base).n_frames
    assert "Frame Time: 0.008333\n" in out.read_text()


def test_edit_without_operations_writes_the_input(gaits, tmp_path, capsys):
    out = tmp_path / "same.bvh"
    assert main(["edit", gaits["walk"], "-o", str(out)]) == 0
    a, b = read_bvh(gaits["walk"]), read_bvh(out)
    assert float(quat.angle_between(a.rotations, b.rotations).max()) < 1e-9


def test_edit_operations_in_order_and_project(gaits, tmp_path, capsys):
    out, proj = tmp_path / "e.bvh", tmp_path / "e.json"
    args = ["edit", gaits["walk"], "-k", "4", "--scale", "2:1.5", "--range", "20:120", "--zero", "3",
            "--translate", "1:0.5", "-o", str(out), "--project", str(proj), "--json"]
    assert main(args) == 0
    ops = _json(capsys)["operations"]
    assert [o["op"] for o in ops] == ["scale", "scale", "translate"]
    assert ops[0]["frames"] is None and ops[1]["frames"] == [20, 120] and ops[1]["component"] == 2
    again = tmp_path / "again.bvh"
    assert main(["apply", str(proj), "-o", str(again)]) == 0
    assert out.read_text() == again.read_text()


def test_edit_with_a_model_projects_the_motion(gaits, tmp_path):
    model = tmp_path / "m.npz"
    assert main(["decompose", gaits["walk"], gaits["sneak"], "-k", "4", "-o", str(model)]) == 0
    other = tmp_path / "walk2.bvh"
    write_bvh(generate("walk", seed=5), other)
    out = tmp_path / "p.npz"
    assert main(["edit", str(other), "--model", str(model), "--zero", "1", "-o", str(out)]) == 0
    from rtedit import pipeline
    from rtedit.decompose.model_file import load_model
    from rtedit.decompose.project_into import project_into
    from rtedit.edit import Scale
    from rtedit.edit.settings import Settings
    from rtedit.io import load
    with np.load(out, allow_pickle=False) as z:
        assert str(z["format"]) == "rtedit-motion/1"
    projected = project_into(load_model(model), load(other))
    expected = pipeline.produce(projected, [Scale(0, 0.0)], Settings()).result
    np.testing.assert_array_equal(load(out).rotations, expected.rotations)
    assert not np.allclose(expected.rotations, load(other).rotations, atol=1e-3)


@pytest.mark.parametrize("args,message", [
    (["--zero", "9"], "component 9 does not exist"),
    (["--scale", "2"], "--scale expects 2 numbers"),
    (["--range", "9:3"], "START < END"),
])
def test_edit_errors(gaits, tmp_path, capsys, args, message):
    code = main(["edit", gaits["walk"], "-o", str(tmp_path / "x.bvh"), *args])
    err = capsys.readouterr().err
    assert code in (1, 2) and message in err and err.count("\n") == 1
    assert not (tmp_path / "x.bvh").exists()


def test_output_never_replaces_input(gaits, capsys):
    assert main(["edit", gaits["walk"], "-o", gaits["walk"], "--force"]) == 1
    assert "replace the input" in capsys.readouterr().err


def test_analyze_with_plot(gaits, tmp_path, capsys):
    plot = tmp_path / "a.png"
    assert main(["analyze", gaits["walk"], gaits["sneak"], "-k", "4", "--plot", str(plot), "--json"]) == 0
    rows = _json(capsys)["components"]
    assert len(rows) == 4 and "d_emotion" in rows[0] and "d_region[legs]" in rows[0]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
