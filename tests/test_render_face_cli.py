"""``rtedit render`` of marker files and marker models as faces: the built-in face by name, a mesh with a
marker map, MediaPipe's mesh for 468 landmarks, retargeting, ``--markers-only``, and bad combinations."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SHARED_DATA, require

from rtedit.cli import main

SIZE = "240x180"


@pytest.fixture(scope="module")
def takes(tmp_path_factory):
    """The built-in neutral and sad takes (2 s) as C3D files, as ``rtedit demo face`` writes them."""
    from rtedit.io import save
    from rtedit.synth.face import face_take
    folder = tmp_path_factory.mktemp("faces")
    out = {}
    for emotion in ("neutral", "sad"):
        take = face_take(emotion, duration=2.0)
        out[emotion] = folder / f"{emotion}.c3d"
        save(take.markers, out[emotion])
    return out


def _png(path) -> np.ndarray:
    from PIL import Image
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def _skin(img: np.ndarray) -> float:
    """Share of warm, skin-like pixels (the face; the points' ramp is orange to yellow, small)."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return float(np.mean((r > 120) & (r > g + 25) & (g > b + 10) & (g > 70)))


def _cyan(img: np.ndarray) -> float:
    return float(np.mean((img[..., 2] > 170) & (img[..., 0] < 120)))


def test_a_take_in_rtedits_layout_is_drawn_on_the_built_in_face(takes, tmp_path, gl_ctx):
    face, dots, points = tmp_path / "face.png", tmp_path / "dots.png", tmp_path / "points.png"
    assert main(["render", str(takes["sad"]), "-o", str(face), "--size", SIZE]) == 0
    assert main(["render", str(takes["sad"]), "-o", str(dots), "--size", SIZE, "--show-markers"]) == 0
    assert main(["render", str(takes["sad"]), "-o", str(points), "--size", SIZE, "--markers-only"]) == 0
    a, b, c = _png(face), _png(dots), _png(points)
    assert _skin(a) > 0.15 and _cyan(a) == 0          # a face, no markers
    assert _cyan(b) > 0.003                            # with the markers on it
    assert _skin(c) < 0.02 and _cyan(c) == 0           # points on the ground grid


def test_takes_side_by_side_a_marker_model_as_a_grid_of_faces_and_its_heat(takes, tmp_path, gl_ctx, capsys):
    both = tmp_path / "both.png"
    assert main(["render", str(takes["neutral"]), str(takes["sad"]), "-o", str(both), "--size", "320x180"]) == 0
    img = _png(both)
    halves = _skin(img[:, :160]), _skin(img[:, 160:])
    assert min(halves) > 0.1  # one face in each cell
    model = tmp_path / "m.npz"
    assert main(["decompose", str(takes["neutral"]), str(takes["sad"]), "-k", "4", "-o", str(model)]) == 0
    grid, heat = tmp_path / "grid.png", tmp_path / "heat.png"
    assert main(["render", str(model), "-o", str(grid), "--size", "320x180"]) == 0
    assert main(["render", str(model), "-o", str(heat), "--size", "320x180", "--heat"]) == 0
    g, h = _png(grid), _png(heat)
    assert _skin(g) > 0.1
    assert _skin(h) < _skin(g) / 2  # the component faces carry the heat ramp instead of skin (the last is all)
    capsys.readouterr()
    assert main(["render", str(takes["sad"]), "-o", str(tmp_path / "x.png"), "--heat"]) == 1
    assert "--components" in capsys.readouterr().err


def test_a_mesh_with_a_marker_map_and_markers_in_another_unit(takes, tmp_path, gl_ctx, capsys):
    from rtedit.face import default_layout, load_default_face
    from rtedit.io import load, save
    from rtedit.io.obj import write_obj
    face = load_default_face()
    write_obj(tmp_path / "face.obj", face.vertices, face.quads)
    (tmp_path / "map.json").write_text(default_layout().to_json_text())
    default, mapped = tmp_path / "default.png", tmp_path / "mapped.png"
    assert main(["render", str(takes["sad"]), "-o", str(default), "--size", SIZE]) == 0
    assert main(["render", str(takes["sad"]), "-o", str(mapped), "--size", SIZE, "--mesh", str(tmp_path / "face.obj"),
                 "--markers", str(tmp_path / "map.json")]) == 0
    assert np.abs(_png(default) - _png(mapped)).mean() < 1.0  # the same face, the same map
    # In millimetres the markers are retargeted onto the face (said in one line) and drawn as before.
    from dataclasses import replace
    sad = load(takes["sad"])
    save(replace(sad, positions=sad.positions * 10.0, units="mm"), tmp_path / "mm.c3d")
    capsys.readouterr()
    assert main(["render", str(tmp_path / "mm.c3d"), "-o", str(tmp_path / "mm.png"), "--size", SIZE,
                 "--frame", "0"]) == 0
    assert "retargeted" in capsys.readouterr().err
    assert main(["render", str(takes["sad"]), "-o", str(tmp_path / "cm.png"), "--size", SIZE, "--frame", "0"]) == 0
    assert np.abs(_png(tmp_path / "mm.png") - _png(tmp_path / "cm.png")).mean() < 3.0


def test_openfaces_68_landmarks_are_drawn_on_the_built_in_face(tmp_path, gl_ctx, capsys):
    from rtedit.face import load_default_face
    from rtedit.io import save
    from rtedit.io.openface import LANDMARK_NAMES
    from rtedit.motion.point_motion import PointMotion
    face = load_default_face()
    w = np.zeros((10, len(face.expression_names)))
    w[:, face.expression_index("jawOpen")] = np.linspace(0.0, 0.5, 10)
    smaller = face.deform(w, vertices=face.landmarks_multipie68) * 0.7 + np.array([3.0, 1.0, -2.0])  # another face
    save(PointMotion(smaller, 30.0, LANDMARK_NAMES, units="cm"), tmp_path / "of.npz")
    capsys.readouterr()
    out = tmp_path / "of.png"
    assert main(["render", str(tmp_path / "of.npz"), "-o", str(out), "--size", SIZE, "--frame", "9"]) == 0
    assert "retargeted" in capsys.readouterr().err
    assert _skin(_png(out)) > 0.1


def test_468_landmarks_on_mediapipes_mesh(tmp_path, gl_ctx, capsys):
    obj = SHARED_DATA / "face" / "mediapipe_canonical_face.obj"
    require(obj.is_file(), f"MediaPipe's canonical face not found at {obj}")
    from rtedit.io import save
    from rtedit.io.obj import read_obj
    from rtedit.motion.point_motion import PointMotion
    v = read_obj(obj).vertices
    frames = np.repeat(v[None], 10, axis=0)
    chin = v[:, 1] < -3.5
    frames[:, chin, 1] -= np.linspace(0, 0.8, 10)[:, None] * np.clip((-3.5 - v[chin, 1]) / 3, 0, 1)  # the jaw drops
    save(PointMotion(frames, 30.0, tuple(f"lm{i}" for i in range(468)), units="cm"), tmp_path / "mp.npz")
    capsys.readouterr()
    assert main(["render", str(tmp_path / "mp.npz"), "-o", str(tmp_path / "no.png"), "--size", SIZE]) == 1
    assert "--mesh" in capsys.readouterr().err
    out = tmp_path / "mp.png"
    assert main(["render", str(tmp_path / "mp.npz"), "-o", str(out), "--size", SIZE, "--frame", "9",
                 "--mesh", str(obj)]) == 0
    assert _skin(_png(out)) > 0.1


def test_bad_face_options_are_refused_in_one_line(takes, tmp_path, capsys):
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth import generate
    write_bvh(generate("walk", cycles=1), tmp_path / "walk.bvh")
    cases = [([str(takes["sad"]), "--markers", "map.json"], "--mesh"),
             ([str(takes["sad"]), "--markers-only", "--show-markers"], "--markers-only"),
             ([str(tmp_path / "walk.bvh"), "--mesh", "face.obj"], "marker files")]
    for args, said in cases:
        capsys.readouterr()
        assert main(["render", *args, "-o", str(tmp_path / "bad.png")]) == 1
        err = capsys.readouterr().err.strip()
        assert said in err and len(err.splitlines()) == 1, err


def test_the_headless_face_demo_renders_the_faces_side_by_side(tmp_path, gl_ctx):
    import imageio.v3 as iio

    from rtedit.app.session import Session
    from rtedit.cli.app_commands import render_face_demo_video
    from rtedit.edit.transfer import TransferSpec
    from rtedit.synth.face import face_take
    session = Session(autosave=False)
    session.open_motions([face_take(e, duration=1.0).markers for e in ("neutral", "sad")], ["neutral", "sad"])
    session.wait()
    session.set_transfer(TransferSpec())
    session.wait()
    out = tmp_path / "demo.gif"
    render_face_demo_video(session, str(out))
    frames = iio.imread(out, index=None)
    assert frames.shape[1:3] == (360, 640) and frames.shape[0] >= 20
    thirds = [_skin(frames[10][:, i * 213:(i + 1) * 213].astype(int)) for i in range(3)]
    assert min(thirds) > 0.05  # neutral, sad, and neutral with sad's emotion
