"""Blender (the bpy package, in its own venv) imports the USD rtedit writes, frame for frame, and
what Blender exports as USD loads in rtedit and decomposes.

Blender turns USD's Y up into its Z up and applies ``metersPerUnit``: a
point ``(x, y, z)`` of a stage with ``metersPerUnit = s`` lands at Blender
``s * (x, -z, y)``. Blender 5 leaves the scene at 24 fps whatever the
stage's rate, so the rate is checked on the stage and frames are matched by
time code (Blender frame ``f`` is time code ``f``).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, clip_path, require

from rtedit.io import load, save
from rtedit.io.usd_mesh import write_mesh_usd
from rtedit.motion.kinematics import height, positions
from rtedit.motion.units import meters_per_unit
from rtedit.synth import face_take
from rtedit.synth.explosion import explosion

@pytest.fixture(autouse=True)
def _usd_core():
    require(importlib.util.find_spec("pxr") is not None, 'usd-core is not installed (pip install -e ".[usd]")')

BLENDER_PYTHON = Path(os.environ.get("RTEDIT_BLENDER_PYTHON", REPO / ".venv-blender" / "bin" / "python"))
HERE = Path(__file__).parent


def _blender(script: str, *args, timeout=120) -> str:
    require(BLENDER_PYTHON.exists(), f"Blender's Python not found at {BLENDER_PYTHON} "
            "(python -m venv .venv-blender && .venv-blender/bin/pip install bpy==5.0.1)")
    r = subprocess.run([str(BLENDER_PYTHON), str(HERE / script), *map(str, args)], capture_output=True, text=True,
                       timeout=timeout, check=False)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout + r.stderr


def _imported(path: Path, n_frames: int, tmp_path: Path, *fps) -> dict:
    out = tmp_path / (path.stem + ".json")
    log = _blender("blender_usd_read.py", out, path, 0, n_frames - 1, *fps)
    assert "Invalid face data" not in log, log[-2000:]
    return json.loads(out.read_text())


def _blender_axes(p: np.ndarray, scale: float) -> np.ndarray:
    return scale * np.stack([p[..., 0], -p[..., 2], p[..., 1]], axis=-1)


def _stage_rate(path: Path) -> float:
    from pxr import Usd
    return Usd.Stage.Open(str(path)).GetTimeCodesPerSecond()


@pytest.fixture(scope="module")
def walk(mocap, tmp_path_factory):
    m = load(clip_path(mocap, "cmu/35_01.bvh"))[1:41]
    path = tmp_path_factory.mktemp("usd") / "walk.usdc"
    save(m, path)
    return m, path


def test_blender_bone_heads_follow_rtedit_every_frame(walk, tmp_path):
    m, path = walk
    got = _imported(path, m.n_frames, tmp_path)
    assert (got["frame_start"], got["frame_end"]) == (0, m.n_frames - 1) and _stage_rate(path) == m.fps
    (frames,) = got["armatures"].values()
    scale = meters_per_unit(m.units)
    want = _blender_axes(positions(m), scale)
    names = m.skeleton.names
    heads = np.array([[fr[names[j]] for j in range(len(names))] for fr in frames])
    err = np.abs(heads - want).max(axis=(1, 2)) / (height(m) * scale)
    assert len(frames) == m.n_frames
    assert err.max() < 1e-5, f"frame {err.argmax()}: {err.max():.3g} of the body height"
    (capsules,) = got["meshes"].values()  # the capsule figure is skinned: it walks with the bones
    hips = np.array(capsules)[:, :].mean(axis=1)
    assert np.ptp(hips[:, 1]) > 0.5 * np.ptp(want[:, 0, 1])


def _face(n_frames=6):
    from rtedit.face.ict import load_default_face
    face = load_default_face()
    weights = face_take("happy", duration=0.5, seed=2).weights[::10][:n_frames]
    return face, weights, np.stack([face.deform(w) for w in weights])


def test_blender_reads_the_face_mesh_cache_every_frame(tmp_path):
    from rtedit.face.rig import vertex_normals
    face, _, vertices = _face()
    path = tmp_path / "face.usdc"
    write_mesh_usd(path, vertices, face.quads, fps=120, units=face.units,
                   normals=np.stack([vertex_normals(v, face.quads) for v in vertices]))
    got = _imported(path, len(vertices), tmp_path)
    (mesh,) = got["meshes"].values()
    want = _blender_axes(vertices, 0.01)
    size = np.ptp(want.reshape(-1, 3), axis=0).max()
    err = np.abs(np.array(mesh) - want).max(axis=(1, 2)) / size
    assert (got["frame_start"], got["frame_end"]) == (0, len(vertices) - 1) and _stage_rate(path) == 120
    assert err.max() < 1e-5, f"frame {err.argmax()}: {err.max():.3g} of the face's size"


def test_setting_blenders_scene_rate_to_the_stages_keeps_every_frame(tmp_path):
    """Blender's importer leaves the scene at 24 fps; the README's workaround, the scene's rate set to
    the stage's ``timeCodesPerSecond`` after the import, plays it at its rate with the same frames."""
    face, _, vertices = _face()
    path = tmp_path / "face.usdc"
    write_mesh_usd(path, vertices, face.quads, fps=120, units=face.units)
    plain, at_rate = _imported(path, len(vertices), tmp_path), _imported(path, len(vertices), tmp_path, 120)
    assert (plain["fps"], at_rate["fps"]) == (24, 120)  # the importer has no option for it (bpy 5.0.1)
    assert plain["meshes"] == at_rate["meshes"] and at_rate["frame_end"] == len(vertices) - 1


def test_blender_reads_components_as_animated_shape_keys(tmp_path):
    face, weights, _ = _face()
    used = np.flatnonzero(np.abs(weights).max(axis=0) > 0.05)[:4]
    names = [face.expression_names[i] for i in used]
    shapes = np.asarray(face.expression_deltas[used], dtype=np.float64)
    path = tmp_path / "shapes.usdc"
    write_mesh_usd(path, face.vertices, face.quads, fps=120, units="cm", shapes=shapes, weights=weights[:, used],
                   shape_names=names)
    got = _imported(path, len(weights), tmp_path)
    (keys,) = got["shape_keys"].values()
    assert [list(k) for k in keys] == [names] * len(weights)
    values = np.array([[k[n] for n in names] for k in keys])
    lo, hi = weights[:, used].min(axis=0), weights[:, used].max(axis=0)
    assert np.abs(values - (weights[:, used] - lo) / (hi - lo)).max() < 1e-6  # each slider's 0..1 is its range
    (mesh,) = got["meshes"].values()
    want = _blender_axes(face.vertices + np.einsum("fk,kvc->fvc", weights[:, used], shapes), 0.01)
    assert np.abs(np.array(mesh) - want).max() < 1e-5 * np.ptp(want.reshape(-1, 3), axis=0).max()


def test_blender_plays_a_face_models_components_unclamped_every_frame(tmp_path):
    """``decompose --components`` on face takes: the component values run far outside Blender's 0..1
    shape-key range, and Blender's evaluated mesh is still rtedit's ``C + sum_i u_i(t) G_i`` on every frame."""
    from rtedit.cli import main
    from rtedit.decompose.ica import MotionICA
    from rtedit.decompose.marker_takes import join_takes
    from rtedit.face.rig import FaceRig
    from rtedit.render.face_mesh import face_basis, face_geometry
    takes = []
    for emotion in ("neutral", "sad"):
        takes.append(tmp_path / f"{emotion}.npz")
        markers = face_take(emotion, duration=0.5, seed=4).markers
        save(dataclasses.replace(markers, positions=markers.positions[::3], fps=markers.fps / 3), takes[-1])
    out = tmp_path / "facegrid.usdc"
    assert main(["decompose", *map(str, takes), "-k", "6", "--seed", "0", "-o", str(out), "--components"]) == 0
    model = MotionICA(6, random_state=0).fit(join_takes([load(p) for p in takes]))
    rig = FaceRig.default()
    _, mean, basis = face_basis(model, rig, face_geometry(rig))
    u = model.sources_
    assert u.min() < -1 and u.max() > 1  # what Blender would clamp
    want = _blender_axes(mean + np.einsum("vck,fk->fvc", basis, u), meters_per_unit(markers.units))
    got = _imported(out, len(u), tmp_path)
    (mesh,) = got["meshes"].values()
    size = np.ptp(want.reshape(-1, 3), axis=0).max()
    err = np.abs(np.array(mesh) - want).max(axis=(1, 2)) / size
    assert len(mesh) == len(u) and err.max() < 1e-5, f"frame {err.argmax()}: {err.max():.3g} of the face's size"
    (keys,) = got["shape_keys"].values()
    values = np.array([list(k.values()) for k in keys])
    assert values.min() >= 0 and values.max() <= 1 and np.ptp(values, axis=0).min() > 0.99  # the sliders' range


def test_blender_reads_the_particles_count_and_positions_every_frame(tmp_path):
    p = explosion(1200, frames=16)
    path = tmp_path / "boom.usdc"
    save(p, path)
    got = _imported(path, p.n_frames, tmp_path)
    (cloud,) = got["clouds"].values()
    alive = p.alive_mask
    assert [len(c) for c in cloud] == list(alive.sum(axis=1))
    assert len(set(alive.sum(axis=1))) > 1  # births: the count changes
    size = np.ptp(p.positions.reshape(-1, 3), axis=0).max()
    from rtedit.motion.temperature_ramp import temperature_colours, temperature_range
    cold, hot = temperature_range(p.attributes["temperature"], alive)
    (colours,) = got["cloud_colours"].values()
    for f, c in enumerate(cloud):
        want = _blender_axes(p.positions[f][alive[f]], 1.0)
        assert np.abs(np.array(c) - want).max() < 1e-6 * size, f"frame {f}"
        ramp = temperature_colours(p.attributes["temperature"][f][alive[f]], hot=hot, cold=cold)[:, :3]
        assert np.abs(np.array(colours[f]) - ramp).max() < 0.01, f"frame {f}: the renderer's ramp"


def test_usd_blender_exported_loads_and_decomposes(walk, tmp_path):
    """Blender's own USD export of the skeleton animation, the mesh cache and the point cache."""
    from rtedit.decompose.ica import MotionICA
    from rtedit.face.rig import vertex_normals
    m, path = walk
    out = tmp_path / "walk_blender.usdc"
    _blender("blender_usd_export.py", path, out)
    back = load(out)
    scale = meters_per_unit(m.units)
    assert back.units == "m" and back.n_frames == m.n_frames and back.skeleton.names == m.skeleton.names
    err = np.abs(positions(back) - positions(m) * scale).max() / (height(m) * scale)
    assert err < 1e-5
    assert MotionICA(3).fit(back).n_components_ == 3

    face, _, vertices = _face()
    cache = tmp_path / "face.usdc"
    write_mesh_usd(cache, vertices, face.quads, fps=120, units=face.units,
                   normals=np.stack([vertex_normals(v, face.quads) for v in vertices]))
    out = tmp_path / "face_blender.usdc"
    _blender("blender_usd_export.py", cache, out)
    mesh = load(out)
    assert mesh.n_points == face.n_vertices and mesh.n_frames == len(vertices)
    assert np.abs(mesh.positions - vertices * 0.01).max() < 1e-5 * np.ptp(vertices * 0.01, axis=(0, 1)).max()
    assert MotionICA(2).fit(mesh).n_components_ == 2

    p = explosion(800, frames=12)
    cloud = tmp_path / "boom.usdc"
    save(p, cloud)
    out = tmp_path / "boom_blender.usdc"
    _blender("blender_usd_export.py", cloud, out)
    points = load(out)
    assert points.kind == "particles" and points.n_points == p.n_points  # no ids: a count that changes
    # Blender's point-cache export leaves out time code 0 (seen with bpy 5.0.1): the last frame is the last
    assert points.n_frames in (p.n_frames - 1, p.n_frames)
    size = np.ptp(p.positions.reshape(-1, 3), axis=0).max()
    assert np.abs(points.positions[-1] - p.positions[-1]).max() < 1e-6 * size
    assert MotionICA(2).fit(points).n_components_ == 2
