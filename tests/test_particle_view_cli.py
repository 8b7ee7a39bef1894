"""Particles from the command line and in an editor session: ``rtedit render`` of particle files (NPZ, PLY
sequences by pattern or by their first file) as sprites, ``--trails``, ``rtedit demo explosion --headless``,
and the session's scales about the first frame (issue 16's editor part)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rtedit.app.panels.edits import record_text
from rtedit.app.session import Session
from rtedit.edit.operations import Scale, Translate

PARTICLES = 3000


def rtedit(*args):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    return subprocess.run([sys.executable, "-m", "rtedit", *map(str, args)], capture_output=True, text=True, env=env,
                          timeout=60)


def _one_line(r) -> str:
    assert r.returncode != 0 and "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rtedit: "), r.stderr
    return lines[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The built-in explosion (3,000 particles) as explosion.npz and explosion.####.ply, and its height x1.5
    about frame 0 as edited.npz."""
    folder = tmp_path_factory.mktemp("explosion")
    r = rtedit("demo", "explosion", "--out", folder, "--particles", PARTICLES)
    assert r.returncode == 0, r.stderr
    r = rtedit("decompose", folder / "explosion.npz", "--json")
    import json
    height = json.loads(r.stdout)["best_components"]["height"]["component"]
    r = rtedit("edit", folder / "explosion.npz", "--scale", f"{height}:1.5@0", "-o", folder / "edited.npz")
    assert r.returncode == 0, r.stderr
    return folder


def _png(path) -> np.ndarray:
    from PIL import Image
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def test_render_draws_particle_files_as_sprites_whichever_way_they_are_named(gl_ctx, files, tmp_path):
    outs = []
    for name in ("explosion.npz", "explosion.####.ply", "explosion.0001.ply"):
        out = tmp_path / f"{name.replace('#', 'h')}.png"
        r = rtedit("render", files / name, "-o", out, "--frame", 110, "--size", "320x180")
        assert r.returncode == 0, r.stderr
        outs.append(_png(out))
    assert np.abs(outs[0] - outs[1]).max() <= 2 and np.array_equal(outs[1], outs[2])
    from rtedit.render.renderer import BACKGROUND
    top = outs[0][:90]
    lit = top[np.abs(top - np.round(np.array(BACKGROUND) * 255)).max(axis=-1) > 25]
    assert lit.shape[0] > 200 and np.median(np.abs(lit[:, 0] - lit[:, 2])) < 30  # a grey smoke cap at frame 110


def test_trails_of_the_original_and_the_edit_side_by_side(gl_ctx, files, tmp_path):
    with_trails, without = tmp_path / "trails.png", tmp_path / "plain.png"
    for out, extra in ((with_trails, ["--trails"]), (without, [])):
        r = rtedit("render", files / "explosion.npz", files / "edited.npz", "-o", out, "--frame", 90,
                   "--size", "480x270", *extra)
        assert r.returncode == 0, r.stderr
    img, plain = _png(with_trails), _png(without)

    def green(a):
        return (a[..., 1] > 180) & (a[..., 0] < 150)
    halves = [green(img[:, :240]).sum(), green(img[:, 240:]).sum()]
    assert min(halves) > 20 and green(plain).sum() == 0  # the top's path over each explosion, none without
    assert np.abs(img - plain).max(axis=-1).astype(bool).mean() > 0.005


def test_bad_particle_inputs_are_one_line(gl_ctx, files, tmp_path):
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth import generate
    line = _one_line(rtedit("render", tmp_path / "missing.####.ply", "-o", tmp_path / "x.png"))
    assert "missing.####.ply" in line and "no file" in line
    walk = tmp_path / "walk.bvh"
    write_bvh(generate("walk", cycles=1), walk)
    assert "--trails" in _one_line(rtedit("render", walk, "--trails", "-o", tmp_path / "x.png"))
    assert "--trails" in _one_line(rtedit("render", files / "explosion.npz", "--trails", "--components",
                                          "-o", tmp_path / "x.png"))
    assert not (tmp_path / "x.png").exists()


def test_demo_explosion_headless_renders_a_video(gl_ctx, tmp_path):
    import imageio.v3 as iio
    out = tmp_path / "demo.gif"
    r = rtedit("demo", "explosion", "--particles", 2000, "--headless", out)
    assert r.returncode == 0, r.stderr
    frames = iio.imread(out, index=None)
    assert frames.shape[0] >= 80 and frames.shape[2] == 640  # 120 frames at 33 fps, as GIF at 25 fps
    assert "exists" in _one_line(rtedit("demo", "explosion", "--particles", 2000, "--headless", out))
    assert "video" in _one_line(rtedit("demo", "explosion", "--headless", tmp_path / "demo.png"))
    assert not (tmp_path / "demo.png").exists()


@pytest.fixture(scope="module")
def session(files):
    s = Session(autosave=False)
    assert s.open([str(files / "explosion.####.ply")])  # what `rtedit view DIR/explosion.####.ply` opens
    s.wait(60)
    yield s
    s.close()


def test_a_particle_session_scales_about_the_first_frame(session):
    s = session
    assert s.results.model is not None and s.state.scale_anchor == 0
    h = s.first_selection()
    from rtedit.analysis.plume import component_features
    assert h == component_features(s.results.model)["best"]["height"]["component"] - 1
    weights = list(s.state.weights)
    weights[h] = 1.5
    state = type(s.state)(**{**s.state.__dict__, "weights": tuple(weights)})
    assert state.edit_records() == [Scale(h, 1.5, anchor=0)]
    assert record_text(state.edit_records()[0].to_dict()) == f"scale component {h + 1}: x1.5, about frame 0"
    # Anchored scales come back from a project as live weights; a scale about no frame stays a record.
    restored = s._restore_records(s.state, [Scale(h, 1.5, anchor=0), Translate(0, 0.5)])
    assert restored.weights[h] == 1.5 and restored.offsets[0] == 0.5 and restored.records == ()
    kept = s._restore_records(s.state, [Scale(h, 1.5)])
    assert kept.weights[h] == 1.0 and kept.records == (Scale(h, 1.5),)
    # The edit keeps the first frame: u'(0) = u(0).
    edited = s.edited(state)
    np.testing.assert_allclose(edited.sources[0], s.results.model.sources_[0], atol=1e-12)


def test_skeleton_sessions_scale_as_the_paper_does():
    from rtedit.synth import generate
    s = Session(autosave=False)
    s.open_motions([generate("walk", cycles=1)], ["walk"])
    s.wait(60)
    assert s.state.scale_anchor is None
    state = type(s.state)(**{**s.state.__dict__, "weights": (2.0,) + tuple(s.state.weights[1:])})
    assert state.edit_records()[0] == Scale(0, 2.0)
    s.close()


def test_the_project_of_a_particle_session_round_trips_the_anchored_weight(files, tmp_path):
    s = Session(autosave=False)
    assert s.open([str(files / "explosion.npz")])
    s.wait(60)
    h = s.first_selection()
    s.set_weight(h, 0.5)
    s.wait(60)
    path = tmp_path / "explosion.json"
    s.save_project(str(path))
    assert '"anchor": 0' in Path(path).read_text()
    again = Session(autosave=False)
    assert again.open([str(path)])
    again.wait(60)
    assert again.state.weights[h] == 0.5 and again.state.records == ()
    again.close()
    s.close()
